#pragma once
// `flexmold check MESH [--units auto|m|cm|mm] [--size-mm L] [--json]`, and
// `flexmold check --mold FILE`: a mold output, whose several pieces are listed with their volumes.

namespace flexcast::cli {

/// Runs the check subcommand on argv[first..]; returns the process exit code (0, 1 or 2).
int run_check_command(int argc, char** argv, int first);

}  // namespace flexcast::cli
