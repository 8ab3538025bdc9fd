// Checks on where a command is to write, made before any work: a missing folder is bad input
// said at once, not an error after minutes of computing.
#pragma once

#include <string>

namespace odeatlas {

/// Why `path` (given as `option`) cannot be written as a new file: its folder is missing, is not
/// a folder, or is not writable; "" when it can.
std::string output_folder_problem(const std::string& path, const std::string& option);

/// Throws InputError with output_folder_problem's reason, if there is one.
void require_output_folder(const std::string& path, const std::string& option);

}  // namespace odeatlas
