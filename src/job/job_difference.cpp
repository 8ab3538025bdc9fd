// Key-by-key differences of two jobs (see job_difference.hpp).
#include "src/job/job_difference.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <map>
#include <set>
#include <sstream>

namespace odeatlas {
namespace {

/// A value as a person reads it: numbers in their shortest exact form, arrays element-wise.
std::string value_text(const toml::node& n) {
  if (const toml::array* a = n.as_array()) {
    std::string s = "[";
    for (std::size_t i = 0; i < a->size(); ++i) s += (i ? ", " : "") + value_text((*a)[i]);
    return s + "]";
  }
  if (n.is_floating_point()) return fmt::format("{}", n.as_floating_point()->get());
  if (n.is_string() && n.as_string()->get().find('\n') != std::string::npos) return n.as_string()->get();  // a model's source
  std::ostringstream s;
  n.visit([&](const auto& v) { s << v; });
  return s.str();
}

void flatten(const toml::node& n, const std::string& key, std::map<std::string, std::string>& out) {
  if (const toml::table* t = n.as_table()) {
    for (const auto& [k, v] : *t) flatten(v, key.empty() ? std::string(k.str()) : key + "." + std::string(k.str()), out);
  } else if (const toml::array* a = n.as_array(); a && !a->empty() && a->front().is_table()) {
    for (std::size_t i = 0; i < a->size(); ++i) flatten((*a)[i], key + "[" + std::to_string(i) + "]", out);
  } else {
    out[key] = value_text(n);
  }
}

/// Two texts of many lines (a model's source): where they first differ, line by line.
std::string lines_difference(const std::string& a, const std::string& b) {
  std::istringstream ia(a), ib(b);
  std::string la, lb;
  for (int line = 1;; ++line) {
    const bool more_a = static_cast<bool>(std::getline(ia, la)), more_b = static_cast<bool>(std::getline(ib, lb));
    if (!more_a && !more_b) return "they differ";
    if (!more_a || !more_b || la != lb) {
      const auto shown = [](bool more, const std::string& l) {
        return more ? "'" + (l.size() > 80 ? l.substr(0, 77) + "..." : l) + "'" : std::string("(its end)");
      };
      return fmt::format("from line {}: atlas {}, this job {}", line, shown(more_a, la), shown(more_b, lb));
    }
  }
}

}  // namespace

std::string job_difference(const std::string& atlas_job, const std::string& this_job) {
  std::map<std::string, std::string> a, b;
  try {
    flatten(toml::parse(atlas_job), "", a);
    flatten(toml::parse(this_job), "", b);
  } catch (const std::exception&) {
    return "the job texts differ";
  }
  std::set<std::string> keys;
  for (const auto& kv : a) keys.insert(kv.first);
  for (const auto& kv : b) keys.insert(kv.first);
  std::string out;
  int shown = 0, more = 0;
  for (const std::string& k : keys) {
    const auto ia = a.find(k), ib = b.find(k);
    const std::string va = ia == a.end() ? "(none)" : ia->second, vb = ib == b.end() ? "(none)" : ib->second;
    if (va == vb) continue;
    const bool long_text = va.find('\n') != std::string::npos || vb.find('\n') != std::string::npos;
    const std::string what = long_text ? lines_difference(va, vb) : "atlas " + va + ", this job " + vb;
    if (shown++ < 4) out += (out.empty() ? "" : "; ") + k + ": " + what;
    else ++more;
  }
  if (more) out += "; " + std::to_string(more) + " more";
  return out.empty() ? "the job texts differ only in form" : out;
}

}  // namespace odeatlas
