#pragma once
// `flexmold unfold patches.ply -o cut_layout.json [--max-stretch S] [--threads N] ...`.

namespace flexcast::cli {

/// Runs the unfold subcommand on argv[first..]; returns the process exit code.
int run_unfold_command(int argc, char** argv, int first);

}  // namespace flexcast::cli
