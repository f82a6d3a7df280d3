#pragma once
// `flexmold supportgen flexmold.stl -o support.stl [--gcode support.gcode] [options]`.

namespace flexcast::cli {

/// Runs the supportgen subcommand on argv[first..]; returns the process exit code (0, 1 or 2).
int run_supportgen_command(int argc, char** argv, int first);

}  // namespace flexcast::cli
