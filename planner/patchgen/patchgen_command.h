#pragma once
// `flexmold patchgen MESH -o patches.ply [--layout vsa|voronoi] [--patches N] [--cuts FILE] ...`.

namespace flexcast::cli {

/// Runs the patchgen subcommand on argv[first..]; returns the process exit code (0, 1 or 2).
int run_patchgen_command(int argc, char** argv, int first);

}  // namespace flexcast::cli
