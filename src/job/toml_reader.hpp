// Typed, checked access to a job's TOML tree, with messages naming the job file, line and key
// (or the --set override a node came from).
#pragma once

#include <toml++/toml.h>

#include <cmath>
#include <cstdlib>
#include <initializer_list>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "src/util/errors.hpp"

namespace odeatlas {

/// Nodes put in by `--set`, with the override that did it (copies lose their source).
using OverrideOrigins = std::map<const toml::node*, std::string>;

/// Where a node came from: "job.toml:12" or "--set solver.rtol=1e-8 (on job.toml)".
inline std::string origin(const toml::node& n, const std::string& source, const OverrideOrigins& overrides) {
  const auto it = overrides.find(&n);
  if (it != overrides.end()) return it->second;
  if (!n.source().path) return "--set";
  return source + ":" + std::to_string(n.source().begin.line);
}

/// Typed, checked access to the job's TOML tree with messages naming key and line.
class Reader {
 public:
  Reader(std::string source, const OverrideOrigins& overrides) : source_(std::move(source)), overrides_(overrides) {}

  [[noreturn]] void fail(const toml::node& n, const std::string& key, const std::string& what) const {
    throw InputError(origin(n, source_, overrides_) + ": " + key + ": " + what);
  }

  /// An error at character `offset` (from 0) of a string's value: "job.toml:12:17: KEY: what"
  /// where the string is written on one line without escapes (its column is then exact), else
  /// "job.toml:12: KEY: at character 5: what".
  [[noreturn]] void fail_in_string(const toml::node& n, const std::string& key, std::size_t offset, const std::string& what) const {
    const auto& where = n.source();
    const std::string& text = n.is_string() ? n.as_string()->get() : std::string();
    const bool exact = where.path && overrides_.find(&n) == overrides_.end() && where.begin.line == where.end.line &&
                       where.end.column - where.begin.column == text.size() + 2;
    if (exact)
      throw InputError(source_ + ":" + std::to_string(where.begin.line) + ":" + std::to_string(where.begin.column + 1 + offset) +
                       ": " + key + ": " + what);
    fail(n, key, "at character " + std::to_string(offset + 1) + ": " + what);
  }

  /// A number: an integer, a float, or a string "p/q" (an exact ratio such as "4/3").
  double number(const toml::node& n, const std::string& key) const {
    std::optional<double> v;
    if (n.is_integer()) v = static_cast<double>(n.as_integer()->get());
    else if (n.is_floating_point()) v = n.as_floating_point()->get();
    else if (n.is_string()) v = ratio(n.as_string()->get());
    if (!v) fail(n, key, std::string("expected a number, got ") + type_name(n));
    if (!std::isfinite(*v)) fail(n, key, "must be finite");
    return *v;
  }

  long long integer(const toml::node& n, const std::string& key, long long lowest, long long highest) const {
    if (!n.is_integer()) fail(n, key, std::string("expected an integer, got ") + type_name(n));
    const long long v = n.as_integer()->get();
    if (v < lowest || v > highest)
      fail(n, key, std::to_string(v) + " is out of range [" + std::to_string(lowest) + ", " + std::to_string(highest) + "]");
    return v;
  }

  bool boolean(const toml::node& n, const std::string& key) const {
    if (!n.is_boolean()) fail(n, key, std::string("expected true or false, got ") + type_name(n));
    return n.as_boolean()->get();
  }

  std::string string(const toml::node& n, const std::string& key) const {
    if (!n.is_string()) fail(n, key, std::string("expected a string, got ") + type_name(n));
    return n.as_string()->get();
  }

  const toml::table& table(const toml::node& n, const std::string& key) const {
    if (!n.is_table()) fail(n, key, std::string("expected a table, got ") + type_name(n));
    return *n.as_table();
  }

  const toml::array& array(const toml::node& n, const std::string& key) const {
    if (!n.is_array()) fail(n, key, std::string("expected an array, got ") + type_name(n));
    return *n.as_array();
  }

  std::vector<double> numbers(const toml::node& n, const std::string& key) const {
    std::vector<double> v;
    const toml::array& a = array(n, key);
    for (std::size_t i = 0; i < a.size(); ++i) v.push_back(number(a[i], key + "[" + std::to_string(i) + "]"));
    return v;
  }

  /// A number or an array of numbers.
  std::vector<double> number_or_numbers(const toml::node& n, const std::string& key) const {
    if (n.is_array()) return numbers(n, key);
    return {number(n, key)};
  }

  void only(const toml::table& t, const std::string& prefix, std::initializer_list<const char*> allowed) const {
    for (const auto& [k, v] : t) {
      bool ok = false;
      for (const char* a : allowed) ok = ok || k.str() == a;
      if (!ok) {
        std::string list;
        for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        fail(v, prefix + std::string(k.str()), "unknown key (allowed here: " + list + ")");
      }
    }
  }

  /// Runs f, prefixing an InputError it throws with the node's origin and key.
  template <class F>
  auto located(const toml::node& n, const std::string& key, F&& f) const {
    try {
      return f();
    } catch (const InputError& e) {
      fail(n, key, e.what());
    }
  }

  static std::optional<double> ratio(const std::string& s) {
    const std::size_t slash = s.find('/');
    if (slash == std::string::npos) return std::nullopt;
    char* end = nullptr;
    const std::string a = s.substr(0, slash), b = s.substr(slash + 1);
    const double num = std::strtod(a.c_str(), &end);
    if (a.empty() || *end != '\0') return std::nullopt;
    const double den = std::strtod(b.c_str(), &end);
    if (b.empty() || *end != '\0' || den == 0) return std::nullopt;
    return num / den;
  }

  static const char* type_name(const toml::node& n) {
    switch (n.type()) {
      case toml::node_type::table: return "a table";
      case toml::node_type::array: return "an array";
      case toml::node_type::string: return "a string";
      case toml::node_type::integer: return "an integer";
      case toml::node_type::floating_point: return "a float";
      case toml::node_type::boolean: return "a boolean";
      default: return "a date or time";
    }
  }

 private:
  std::string source_;
  const OverrideOrigins& overrides_;
};

}  // namespace odeatlas
