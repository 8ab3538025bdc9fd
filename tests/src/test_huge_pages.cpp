// Large tile buffers advised into transparent huge pages (src/util/huge_pages.hpp): the values
// are what assign would give, and on Linux the kernel has the advice on the buffer's mapping.
#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "src/util/huge_pages.hpp"

namespace odeatlas {
namespace {

TEST(HugePages, AssignGivesNCopiesOfTheValue) {
  std::vector<double> v{1.0, 2.0};
  for (const std::size_t n : {std::size_t(3), std::size_t(5) << 20, std::size_t(1000)}) {  // small, 40 MB, smaller again
    assign_in_huge_pages(v, n, 2.5);
    ASSERT_EQ(v.size(), n);
    EXPECT_EQ(v.front(), 2.5);
    EXPECT_EQ(v[n / 2], 2.5);
    EXPECT_EQ(v.back(), 2.5);
  }
  std::vector<long long> w;
  assign_in_huge_pages(w, 7);
  EXPECT_EQ(w, std::vector<long long>(7, 0));
  advise_huge_pages(nullptr, 1 << 30);  // harmless
  advise_huge_pages(w.data(), w.size() * sizeof(long long));
}

/// The VmFlags line of the mapping in /proc/self/smaps that contains address a ("" if none).
std::string vm_flags_at(std::uintptr_t a) {
  std::ifstream smaps("/proc/self/smaps");
  std::string line;
  bool inside = false;
  while (std::getline(smaps, line)) {
    std::uintptr_t lo = 0, hi = 0;
    char dash = 0;
    std::istringstream head(line);
    if (head >> std::hex >> lo >> dash >> hi && dash == '-' && line.find(':') > line.find(' ')) {
      inside = lo <= a && a < hi;
      continue;
    }
    if (inside && line.rfind("VmFlags:", 0) == 0) return line;
  }
  return "";
}

TEST(HugePages, LargeBuffersCarryTheAdvice) {
  std::ifstream mode("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string modes;
  if (!std::getline(mode, modes)) GTEST_SKIP() << "no transparent huge pages on this machine";
  std::vector<double> v;
  assign_in_huge_pages(v, std::size_t(4) << 20, 1.0);  // 32 MB
  const std::uintptr_t middle = reinterpret_cast<std::uintptr_t>(v.data() + v.size() / 2);
  const std::string flags = vm_flags_at(middle);
  ASSERT_FALSE(flags.empty()) << "no mapping found for the buffer";
  EXPECT_NE(flags.find(" hg"), std::string::npos) << flags << " (THP modes: " << modes << ")";
}

}  // namespace
}  // namespace odeatlas
