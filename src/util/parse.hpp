// Strict parsing of numbers and lists from the command line, with messages naming the input.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace odeatlas {

/// A finite double from the whole of `text`; InputError naming `what` otherwise.
double parse_finite(const std::string& text, const std::string& what);

/// A positive integer from the whole of `text`.
long long parse_count(const std::string& text, const std::string& what);

/// "v1,v2,..." into finite doubles.
std::vector<double> parse_list(const std::string& text, const std::string& what);

/// "name=value" into its two halves (both non-empty).
std::pair<std::string, std::string> split_assignment(const std::string& text, const std::string& what);

}  // namespace odeatlas
