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
    if (shown++ < 4) out += (out.empty() ? "" : "; ") + k + ": atlas " + va + ", this job " + vb;
    else ++more;
  }
  if (more) out += "; " + std::to_string(more) + " more";
  return out.empty() ? "the job texts differ only in form" : out;
}

}  // namespace odeatlas
