// This machine's host name (gethostname), as locks and tile provenance name it.
#pragma once

#include <unistd.h>

#include <string>

namespace odeatlas {

inline std::string host_name() {
  char name[256] = {};
  gethostname(name, sizeof name - 1);
  return name;
}

}  // namespace odeatlas
