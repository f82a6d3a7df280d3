#pragma once
// The planner's exceptions. Each message says what was wrong, where (face or vertex index, byte
// offset, line) and what to do; command-line tools turn them into one stderr line and an exit code.

#include <stdexcept>
#include <string>

namespace flexcast {

/// Process exit codes shared by every planner command (documented in README.md).
enum ExitCode : int {
  kExitOk = 0,           ///< success; the mesh is valid
  kExitUsageOrIo = 1,    ///< bad command line, missing or unreadable file, unwritable output
  kExitInvalidMesh = 2,  ///< the input is not a usable mesh (parse error or geometric defect)
  kExitNotRemovable =
      3,  ///< not removable: a layout over --max-stretch, or mold pieces that do not come off
};

/// Base of every planner error; carries the exit code a tool should return.
class PlannerError : public std::runtime_error {
 public:
  /// Builds an error with its message and the exit code a tool should return for it.
  PlannerError(const std::string& message, int exit_code)
      : std::runtime_error(message), exit_code_(exit_code) {}
  /// Exit code a command-line tool returns for this error.
  int exit_code() const { return exit_code_; }

 private:
  int exit_code_;
};

/// The file's contents are not a valid mesh (syntax, truncation, out-of-range index, NaN).
class InvalidMesh : public PlannerError {
 public:
  /// Builds the error; the message names the defect and where it is.
  explicit InvalidMesh(const std::string& message) : PlannerError(message, kExitInvalidMesh) {}
};

/// A file could not be opened, read or written.
class IoError : public PlannerError {
 public:
  /// Builds the error; the message names the file and the system's reason.
  explicit IoError(const std::string& message) : PlannerError(message, kExitUsageOrIo) {}
};

/// The command line or an option value is wrong.
class UsageError : public PlannerError {
 public:
  /// Builds the error; the message names the option and what is accepted.
  explicit UsageError(const std::string& message) : PlannerError(message, kExitUsageOrIo) {}
};

/// A generated mold failed its own check (a cut not open, pieces joined or loose).
class InvalidMold : public PlannerError {
 public:
  /// Builds the error; the message names the cut or piece and the place.
  explicit InvalidMold(const std::string& message) : PlannerError(message, kExitInvalidMesh) {}
};

/// A numerical solver did not converge or a factorisation failed.
class SolverFailed : public PlannerError {
 public:
  /// Builds the error; the message names the solver and the failing input.
  explicit SolverFailed(const std::string& message) : PlannerError(message, kExitInvalidMesh) {}
};

/// A cut layout whose mold would not come off the cast (over the stretch limit, a piece stuck,
/// or not verified), refused by a stage that would build on it.
class NotRemovable : public PlannerError {
 public:
  /// Builds the error; the message names the piece, its stretch and the limit.
  explicit NotRemovable(const std::string& message) : PlannerError(message, kExitNotRemovable) {}
};

}  // namespace flexcast
