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

TEST(FlexmoldHelp, HelpShowsTheLibrarysDefaultsAndUnits) {
  const testing::ScratchDir dir;
  const testing::ToolRun mold = testing::run_flexmold("moldgen --help", dir.path());
  EXPECT_THAT(mold.out, ::testing::ContainsRegex("--thickness-mm MM=2\\.5 +mold wall"));
  EXPECT_THAT(mold.out, ::testing::ContainsRegex("--gap-mm MM=0\\.3 +cut gap"));
  const testing::ToolRun unfold = testing::run_flexmold("unfold --help", dir.path());
  EXPECT_THAT(unfold.out, ::testing::ContainsRegex("--pd-iterations N=20 +projective"));
  EXPECT_THAT(unfold.out, ::testing::ContainsRegex("--max-stretch S=1\\.5 +every piece"));
}

TEST(FlexmoldHelp, RefusedValuesNameTheOption) {
  const testing::ScratchDir dir;
  struct Case {
    const char* line;
    const char* says;
  };
  for (const Case c :
       {Case{"moldgen a.json b.obj -o m.stl --gap-mm", "--gap-mm needs a value"},
        Case{"moldgen a.json b.obj -o m.stl --gap-mm wide",
             "--gap-mm must be a number, got 'wide'"},
        Case{"unfold p.ply -o c.json --threads -1", "--threads must be a whole number >= 0"},
        Case{"patchgen m.obj -o p.ply --layout hexagons", "--layout"},
        Case{"recipe f.json -o r.json --colour red", "unknown option --colour"},
        Case{"supportgen f.stl -o s.stl extra.stl", "unexpected argument 'extra.stl'"},
        Case{"plan ball.obj -o job --mesh-tolerance-mm -1",
             "--mesh-tolerance-mm must be >= 0 mm (0: every voxel's triangles), got -1"},
        Case{"plan ball.obj", "-o is required\nusage: flexmold plan [OPTIONS] MESH"}}) {
    const testing::ToolRun run = testing::run_flexmold(c.line, dir.path());
    EXPECT_EQ(run.exit_code, 1) << c.line << "\n" << run.err;
    EXPECT_THAT(run.err, HasSubstr(c.says)) << c.line;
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
