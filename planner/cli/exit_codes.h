#pragma once
// The exit codes of every flexmold command, in one table: the enum the planner's errors carry
// (errors.h) and the words `flexmold --help` and README.md give them.

namespace flexcast {

/// Process exit codes shared by every planner command.
enum ExitCode : int {
  kExitOk = 0,            ///< success; check: the mesh is valid
  kExitUsageOrIo = 1,     ///< bad command line or option value, missing or unreadable input,
                          ///< unwritable output
  kExitInvalidMesh = 2,   ///< the input is not a usable mesh (parse error or geometric defect);
                          ///< repair: it cannot be repaired; moldgen: the mold failed its check
  kExitNotRemovable = 3,  ///< not removable: a layout over the stretch limit, or mold pieces that
                          ///< do not come off; the mold is not built
};

/// One row of the table: the code, its words in one line, and what the user does about it.
struct ExitCodeRow {
  ExitCode code;       ///< the process exit code
  const char* brief;   ///< for the usage line ("invalid mesh (repair: cannot be repaired)")
  const char* action;  ///< what to do about it
};

/// The table, in code order.
inline constexpr ExitCodeRow kExitCodeTable[] = {
    {kExitOk, "ok", "nothing"},
    {kExitUsageOrIo, "usage or I/O error",
     "fix the command line, the option value or the file named"},
    {kExitInvalidMesh, "invalid mesh (repair: cannot be repaired)",
     "repair the mesh (flexmold repair, or plan --repair); moldgen: a finer --voxel-mm or a wider "
     "--gap-mm"},
    {kExitNotRemovable, "not removable",
     "more patches (--patches) or a higher --max-stretch for a softer mold"},
};

}  // namespace flexcast
