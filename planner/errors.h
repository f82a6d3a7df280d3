#pragma once
// The planner's exceptions. Each message says what was wrong, where (face or vertex index, byte
// offset, line) and what to do; command-line tools turn them into one stderr line and an exit code.

#include <stdexcept>
#include <string>

#include "planner/cli/exit_codes.h"

namespace flexcast {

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

/// An option's value is out of range. The library names the options struct's field (e.g.
/// "shell_thickness_mm"); a command-line tool maps it to its flag (planner/cli/option_flags.h).
class InvalidOption : public UsageError {
 public:
  /// Builds the error for `field`; `requirement` says what is accepted ("must be positive, got 0").
  InvalidOption(const std::string& field, const std::string& requirement)
      : UsageError(field + " " + requirement), field_(field), requirement_(requirement) {}
  /// The options struct's field, e.g. "shell_thickness_mm".
  const std::string& field() const { return field_; }
  /// What is accepted and what was given.
  const std::string& requirement() const { return requirement_; }

 private:
  std::string field_, requirement_;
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
