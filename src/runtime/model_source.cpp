// Model sources (see model_source.hpp).
#include "src/runtime/model_source.hpp"

#include <algorithm>
#include <fstream>
#include <regex>
#include <sstream>
#include <vector>

#include "src/util/errors.hpp"

namespace odeatlas {

ModelSource read_model_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read the model file");
  std::ostringstream text;
  text << in.rdbuf();
  return {text.str(), path};
}

namespace {

/// The text with comments and string literals blanked (same length), so that the scan below
/// sees only code.
std::string code_only(const std::string& s) {
  std::string out = s;
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (out.compare(i, 2, "//") == 0) {
      while (i < out.size() && out[i] != '\n') out[i++] = ' ';
    } else if (out.compare(i, 2, "/*") == 0) {
      const std::size_t end = out.find("*/", i + 2);
      const std::size_t stop = end == std::string::npos ? out.size() : end + 2;
      for (; i < stop; ++i)
        if (out[i] != '\n') out[i] = ' ';
      --i;
    } else if (out[i] == '"') {
      for (++i; i < out.size() && out[i] != '"'; ++i) {
        if (out[i] == '\\') out[i++] = ' ';
        if (i < out.size()) out[i] = ' ';
      }
    }
  }
  return out;
}

int line_of(const std::string& s, std::size_t pos) {
  return 1 + static_cast<int>(std::count(s.begin(), s.begin() + static_cast<long>(pos), '\n'));
}

}  // namespace

std::string model_type(const ModelSource& src) {
  const std::string code = code_only(src.text);
  // Each struct or class whose own body (up to its closing brace) declares `name`.
  static const std::regex head(R"((struct|class)\s+([A-Za-z_]\w*)\s*(final\s*)?\{)");
  static const std::regex name_decl(R"(static\s+constexpr\s+const\s+char\s*\*\s*name\s*=)");
  std::vector<std::pair<std::string, std::size_t>> found;
  std::size_t outer_close = 0;  // the end of the last top-level struct: structs nested in it are not models
  for (auto it = std::sregex_iterator(code.begin(), code.end(), head); it != std::sregex_iterator(); ++it) {
    if (static_cast<std::size_t>(it->position(0)) < outer_close) continue;
    const std::size_t open = static_cast<std::size_t>(it->position(0) + it->length(0)) - 1;
    int depth = 0;
    std::size_t close = open;
    for (; close < code.size(); ++close) {
      if (code[close] == '{') ++depth;
      if (code[close] == '}' && --depth == 0) break;
    }
    outer_close = close;
    // `name` at the struct's own level: blank nested braces first.
    std::string body = code.substr(open + 1, close - open - 1);
    int d = 0;
    for (char& ch : body) {
      if (ch == '{') ++d;
      const bool nested = d > 0;
      if (ch == '}') --d;
      if (nested) ch = ' ';
    }
    if (std::regex_search(body, name_decl)) found.emplace_back((*it)[2].str(), static_cast<std::size_t>(it->position(0)));
  }
  if (found.empty())
    throw InputError(src.origin + ": no model in it (a struct with `static constexpr const char* name = \"...\";`, docs/models.md)");
  if (found.size() > 1)
    throw InputError(src.origin + ":" + std::to_string(line_of(src.text, found[1].second)) + ": a second model (" + found[1].first +
                     ", after " + found[0].first + "); a model file holds one");
  // The namespaces open at the struct: every `namespace A::B {` before it whose block has not closed.
  static const std::regex ns(R"(namespace\s+([A-Za-z_][\w:]*)\s*\{)");
  std::vector<std::pair<std::string, int>> open;  // name, brace depth at its opening
  int depth = 0;
  std::size_t at = 0;
  const std::size_t target = found[0].second;
  auto it = std::sregex_iterator(code.begin(), code.end(), ns);
  for (; at < target; ++at) {
    if (it != std::sregex_iterator() && static_cast<std::size_t>(it->position(0)) == at) {
      open.emplace_back((*it)[1].str(), depth);
      ++depth;  // its brace
      at = static_cast<std::size_t>(it->position(0) + it->length(0)) - 1;
      ++it;
      continue;
    }
    if (code[at] == '{') ++depth;
    if (code[at] == '}') {
      --depth;
      if (!open.empty() && open.back().second == depth) open.pop_back();
    }
  }
  std::string qualified;
  for (const auto& [n, d] : open) qualified += n + "::";
  return qualified + found[0].first;
}

}  // namespace odeatlas
