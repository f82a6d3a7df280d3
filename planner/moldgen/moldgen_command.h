#pragma once
// `flexmold moldgen cut_layout.json MESH -o flexmold.stl [options]`.

namespace flexcast::cli {

/// Runs the moldgen subcommand on argv[first..]; returns the process exit code (0, 1 or 2).
int run_moldgen_command(int argc, char** argv, int first);

}  // namespace flexcast::cli
