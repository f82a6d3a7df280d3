// The celld binary's command line, as a user meets it: --help lists every flag with its unit and
// default, and a usage error is one line naming the flag, then the synopsis, exit code 1.
#include <sys/wait.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "tests/helpers/scratch_dir.h"

namespace flexcast::cell {
namespace {

struct CelldRun {
  int exit_code = -1;
  std::string out, err;
};

std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Runs `celld ARGS` (a shell command line); celld exits before it would start anything.
CelldRun celld(const std::string& args) {
  testing::ScratchDir dir;
  const std::string command = FLEXCAST_BUILD_DIR "/cell/celld " + args + " >" +
                              (dir / "out").string() + " 2>" + (dir / "err").string();
  const int status = std::system(command.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(dir / "out"), slurp(dir / "err")};
}

TEST(CelldCli, HelpListsTheFlagsWithUnitsDefaultsAndExitCodes) {
  const CelldRun r = celld("--help");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  for (const char* text :
       {"--config FILE", "--sim", "--endpoints FILE", "--state-dir DIR", "--listen HOST:PORT",
        "--time-scale K=1", "device seconds per wall second", "--seed N=1", "--faults SPEC",
        "--auto-operator S[,FAULTY]", "usage: celld --config cell.toml", "Exit codes: 0"}) {
    EXPECT_NE(r.out.find(text), std::string::npos) << "no '" << text << "' in\n" << r.out;
  }
  EXPECT_EQ(r.err, "");
}

TEST(CelldCli, UsageErrorsNameTheFlagAndExitOne) {
  CelldRun r = celld("--sim --state-dir d --bogus");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err.rfind("celld: unknown argument '--bogus'\nusage: celld --config", 0), 0u)
      << r.err;
  EXPECT_EQ(r.out, "");
  r = celld("--config");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err.rfind("celld: option --config needs a value\n", 0), 0u) << r.err;
  r = celld("--sim --state-dir d --seed 1.5");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err.rfind("celld: --seed needs a whole number, got '1.5'\n", 0), 0u) << r.err;
}

TEST(CelldCli, AFlagGivenTwiceKeepsItsLastValue) {
  // The last --time-scale (0) is the one checked; the first alone would be valid.
  const CelldRun r = celld("--sim --state-dir d --time-scale 2 --time-scale 0");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err.rfind("celld: --time-scale needs a positive number, got '0'\n", 0), 0u) << r.err;
}

}  // namespace
}  // namespace flexcast::cell
