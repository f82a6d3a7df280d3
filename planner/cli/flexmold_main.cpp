// flexmold: the FlexMold planner's command-line tool. One subcommand per stage of the seed's
// pipeline, each a thin shell over the stage's library call, its options declared with CLI11
// (planner/cli/command_line.h); the exit codes are the table in
// planner/cli/exit_codes.h. A library error names an options field; it is shown with its flag.

#include <cstdio>
#include <cstring>
#include <exception>
#include <new>
#include <string>

#include "flexcast_version.h"
#include "planner/cli/check_command.h"
#include "planner/cli/command_line.h"
#include "planner/cli/exit_codes.h"
#include "planner/cli/option_flags.h"
#include "planner/errors.h"
#include "planner/moldgen/moldgen_command.h"
#include "planner/patchgen/patchgen_command.h"
#include "planner/pipeline/plan_command.h"
#include "planner/recipe/recipe_command.h"
#include "planner/repair/repair_command.h"
#include "planner/supportgen/supportgen_command.h"
#include "planner/unfolder/unfold_command.h"

namespace {

struct Subcommand {
  const char* name;
  int (*run)(int, char**, int);
  const char* summary;
};

constexpr Subcommand kSubcommands[] = {
    {"check", flexcast::cli::run_check_command,
     "check MESH | check --mold flexmold.stl     validate a mesh (or a mold) for casting"},
    {"repair", flexcast::cli::run_repair_command,
     "repair MESH -o FIXED                       make it castable"},
    {"patchgen", flexcast::cli::run_patchgen_command,
     "patchgen MESH -o patches.ply               initial patch layout"},
    {"unfold", flexcast::cli::run_unfold_command,
     "unfold patches.ply -o cut_layout.json      simulation-driven cut optimiser"},
    {"moldgen", flexcast::cli::run_moldgen_command,
     "moldgen CUT_LAYOUT.json MESH -o flexmold.stl   build the mold"},
    {"supportgen", flexcast::cli::run_supportgen_command,
     "supportgen flexmold.stl -o support.stl     PLA cradle (and its G-code)"},
    {"plan", flexcast::cli::run_plan_command,
     "plan MESH -o DIR                           every stage, resumable, report.html"},
    {"recipe", flexcast::cli::run_recipe_command,
     "recipe flexmold.json -o recipe.json        casting recipe"},
};

int usage(FILE* out) {
  std::fprintf(out,
               "usage: flexmold COMMAND ...   (flexmold COMMAND --help: its options; flexmold "
               "--version)\n");
  for (const Subcommand& s : kSubcommands) std::fprintf(out, "  flexmold %s\n", s.summary);
  std::fprintf(out, "exit codes:");
  for (const flexcast::ExitCodeRow& row : flexcast::kExitCodeTable)
    std::fprintf(out, "%s %d %s", row.code == flexcast::kExitOk ? "" : ",", row.code, row.brief);
  std::fprintf(out, "\n");
  return out == stdout ? 0 : flexcast::kExitUsageOrIo;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage(stderr);
  if (!std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) return usage(stdout);
  if (!std::strcmp(argv[1], "--version")) {
    std::printf("flexmold %s (commit %s)\n", FLEXCAST_VERSION, FLEXCAST_GIT_COMMIT);
    return flexcast::kExitOk;
  }
  for (const Subcommand& s : kSubcommands) {
    if (std::strcmp(argv[1], s.name) != 0) continue;
    try {
      return s.run(argc, argv, 2);
    } catch (const flexcast::cli::HelpRequested& help) {
      std::printf("%s", help.what());
      return flexcast::kExitOk;
    } catch (const flexcast::InvalidOption& e) {
      std::fprintf(stderr, "flexmold %s: %s %s\n", s.name,
                   flexcast::cli::flag_for_field(s.name, e.field()).c_str(),
                   flexcast::cli::with_flags(s.name, e.requirement()).c_str());
      return e.exit_code();
    } catch (const flexcast::PlannerError& e) {
      std::fprintf(stderr, "flexmold %s: %s\n", s.name,
                   flexcast::cli::with_flags(s.name, e.what()).c_str());
      return e.exit_code();
    } catch (const std::bad_alloc&) {
      std::fprintf(stderr, "flexmold %s: out of memory\n", s.name);
      return flexcast::kExitUsageOrIo;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "flexmold %s: internal error: %s\n", s.name, e.what());
      return flexcast::kExitUsageOrIo;
    }
  }
  std::fprintf(stderr, "flexmold: unknown command '%s'\n", argv[1]);
  return usage(stderr);
}
