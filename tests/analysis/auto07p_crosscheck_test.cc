// Runs tests/auto07p/crosscheck.sh: the reduced 1-D game's Hopf point, cycle
// periods and Floquet multipliers from `covgame bifurcate` against AUTO-07p
// on an independent Fortran model (tests/auto07p/rgame.f90). Fails (never
// skips) when auto-07p is missing; scripts/setup.sh installs it.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

namespace {

TEST(Auto07pCrosscheckTest, HopfPointPeriodsAndMultipliersAgree) {
  const std::string command = std::string("bash '") + COVGAME_SOURCE_DIR +
                              "/tests/auto07p/crosscheck.sh' '" + COVGAME_CLI_PATH + "'";
  EXPECT_EQ(std::system(command.c_str()), 0) << "see the comparison printed above";
}

}  // namespace
