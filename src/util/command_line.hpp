// This process's command line, as one line of text (for the lock's holder and the atlas's history).
#pragma once

#include <string>

namespace odeatlas {

/// The words of /proc/self/cmdline joined by spaces ("" where /proc is not there).
std::string command_line();

}  // namespace odeatlas
