// A stable 64-bit hash of text (FNV-1a), printed as 16 hex digits: an atlas's job identity.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>

namespace odeatlas {

inline std::string fnv1a_hex(const std::string& text) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace odeatlas
