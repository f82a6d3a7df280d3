// `flexmold COMMAND --help` on every command: its usage line and the options it accepts, on
// stdout, exit 0, and nothing run (a --help among real arguments writes no output file).

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "tests/helpers/scratch_dir.h"
#include "tests/planner/helpers/tool_runner.h"

namespace flexcast {
namespace {

using ::testing::HasSubstr;

TEST(FlexmoldHelp, EveryCommandPrintsItsUsageAndOptions) {
  const testing::ScratchDir dir;
  struct Case {
    const char* command;
    const char* option;  // one option the command is known to take
  };
  for (const Case c : {Case{"check", "--units"}, Case{"repair", "--max-deviation-mm"},
                       Case{"patchgen", "--patches"}, Case{"unfold", "--max-stretch"},
                       Case{"moldgen", "--thickness-mm"}, Case{"supportgen", "--gcode"},
                       Case{"plan", "--size-mm"}, Case{"recipe", "--resin"}}) {
    for (const char* help : {"--help", "-h"}) {
      const testing::ToolRun run =
          testing::run_flexmold(std::string(c.command) + " " + help, dir.path());
      EXPECT_EQ(run.exit_code, 0) << c.command << " " << help << "\n" << run.err;
      EXPECT_THAT(run.out, HasSubstr(std::string("usage: flexmold ") + c.command)) << c.command;
      EXPECT_THAT(run.out, HasSubstr(std::string(c.option))) << c.command;
      EXPECT_TRUE(run.err.empty()) << c.command << ": " << run.err;
    }
  }
}

TEST(FlexmoldHelp, HelpAmongRealArgumentsRunsNothing) {
  const testing::ScratchDir dir;
  const auto out = dir.path() / "never.ply";
  const testing::ToolRun run =
      testing::run_flexmold("patchgen missing.obj -o " + out.string() + " --help", dir.path());
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace flexcast
