// Checks on where a command is to write (see output_path.hpp).
#include "src/util/output_path.hpp"

#include <unistd.h>

#include <filesystem>

#include "src/util/errors.hpp"

namespace odeatlas {

std::string output_folder_problem(const std::string& path, const std::string& option) {
  std::error_code ec;
  const std::filesystem::path folder = std::filesystem::absolute(path, ec).parent_path();
  const std::string where = option + " " + path + ": ";
  if (!std::filesystem::exists(folder, ec)) return where + "the folder " + folder.string() + " does not exist";
  if (!std::filesystem::is_directory(folder, ec)) return where + folder.string() + " is not a folder";
  if (access(folder.c_str(), W_OK | X_OK) != 0) return where + "the folder " + folder.string() + " is not writable";
  return "";
}

void require_output_folder(const std::string& path, const std::string& option) {
  const std::string problem = output_folder_problem(path, option);
  if (!problem.empty()) throw InputError(problem);
}

}  // namespace odeatlas
