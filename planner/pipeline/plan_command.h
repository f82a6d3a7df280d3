#pragma once
// `flexmold plan MESH -o DIR`: every stage of the pipeline in one command, resumable.

namespace flexcast::cli {

/// Runs the plan subcommand on argv[first..]; returns the process exit code.
int run_plan_command(int argc, char** argv, int first);

}  // namespace flexcast::cli
