// Strict parsing of numbers and lists from the command line.
#include "src/util/parse.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "src/util/errors.hpp"

namespace odeatlas {

double parse_finite(const std::string& text, const std::string& what) {
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  if (text.empty() || end != begin + text.size())
    throw InputError(what + ": '" + text + "' is not a number");
  if (!std::isfinite(v) || errno == ERANGE)
    throw InputError(what + ": '" + text + "' is not a finite number");
  return v;
}

long long parse_count(const std::string& text, const std::string& what) {
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(begin, &end, 10);
  if (text.empty() || end != begin + text.size() || errno == ERANGE)
    throw InputError(what + ": '" + text + "' is not an integer");
  if (v <= 0) throw InputError(what + ": " + text + " must be positive");
  return v;
}

std::vector<double> parse_list(const std::string& text, const std::string& what) {
  std::vector<double> values;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    values.push_back(parse_finite(item, what + " value " + std::to_string(values.size() + 1)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return values;
}

std::pair<std::string, std::string> split_assignment(const std::string& text, const std::string& what) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw InputError(what + ": '" + text + "' is not of the form name=value");
  return {text.substr(0, eq), text.substr(eq + 1)};
}

}  // namespace odeatlas
