// Whether a process counts as started by an MPI launcher (src/run/mpi_start.hpp): only then may
// it be one rank of several, so only without one does odeatlas start MPI as an isolated singleton.
#include <gtest/gtest.h>

#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "src/run/mpi_start.hpp"

namespace odeatlas {
namespace {

const std::vector<std::string> launcher_variables = {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE",
                                                     "PMI_FD"};

/// Clears the launcher variables for a test and puts back what was there.
class LauncherEnvironment : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const std::string& name : launcher_variables) {
      const char* value = std::getenv(name.c_str());
      saved_.push_back(value ? std::optional<std::string>(value) : std::nullopt);
      unsetenv(name.c_str());
    }
  }
  void TearDown() override {
    for (std::size_t i = 0; i < launcher_variables.size(); ++i) {
      if (saved_[i]) setenv(launcher_variables[i].c_str(), saved_[i]->c_str(), 1);
      else unsetenv(launcher_variables[i].c_str());
    }
  }

 private:
  std::vector<std::optional<std::string>> saved_;
};

TEST_F(LauncherEnvironment, PlainProcessIsASingleton) {
  EXPECT_FALSE(started_by_mpi_launcher());
  setenv("SLURM_PROCID", "0", 1);  // a batch script's own shell: still no MPI launcher
  EXPECT_FALSE(started_by_mpi_launcher());
  unsetenv("SLURM_PROCID");
}

TEST_F(LauncherEnvironment, EachLauncherIsRecognised) {
  for (const std::string& name : launcher_variables) {
    setenv(name.c_str(), "1", 1);
    EXPECT_TRUE(started_by_mpi_launcher()) << name;
    unsetenv(name.c_str());
  }
}

}  // namespace
}  // namespace odeatlas
