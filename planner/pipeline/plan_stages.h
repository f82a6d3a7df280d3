#pragma once
// The stages of `flexmold plan` and their bookkeeping: a stage is skipped when a stamp in
// DIR/.stamps records the same inputs (content hashes) and options, and its outputs exist.
//
//   check ─► patchgen ─► unfold ─► moldgen ─► supportgen ─► recipe ─► report
//   (each: inputs + options hashed ─► stamp matches and outputs exist? ─► skip : run, then stamp)

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace flexcast {

/// One stage: its library call, the options that decide a rerun, and the files it reads and
/// writes.
struct PlanStage {
  std::string name;                                ///< e.g. "unfold"
  std::vector<std::string> arguments;              ///< its options, as `flexmold NAME` takes them
  std::vector<std::filesystem::path> inputs;       ///< files whose contents decide a rerun
  std::vector<std::filesystem::path> outputs;      ///< files the stage must leave behind
  std::vector<std::string> untracked_arguments{};  ///< options that do not change the result
                                                   ///< (--threads), not hashed
  std::function<int()> run{};                      ///< runs the stage; returns its ExitCode
};

/// FNV-1a 64 of the stage's name, arguments and input contents, as hex; IoError if an input is
/// unreadable.
std::string stage_fingerprint(const PlanStage& stage);

/// True when DIR/.stamps/<name> holds `fingerprint` and every output exists.
bool stage_is_current(const PlanStage& stage, const std::filesystem::path& dir,
                      const std::string& fingerprint);

/// Records a finished stage (atomically).
void stamp_stage(const PlanStage& stage, const std::filesystem::path& dir,
                 const std::string& fingerprint);

}  // namespace flexcast
