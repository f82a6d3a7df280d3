#include "cell/batch/batch_model.h"

#include <array>
#include <utility>

#include "cell/batch/enum_names.h"

namespace flexcast::cell {
namespace {

constexpr std::array<std::pair<TrayPhase, const char*>, 8> kTrayPhases = {{
    {TrayPhase::kSupports, "supports"},
    {TrayPhase::kMoldChange, "mold_change"},
    {TrayPhase::kPrepare, "prepare"},
    {TrayPhase::kPour, "pour"},
    {TrayPhase::kRock, "rock"},
    {TrayPhase::kCure, "cure"},
    {TrayPhase::kDemold, "demold"},
    {TrayPhase::kIdle, "idle"},
}};

constexpr std::array<std::pair<ReplicaState, const char*>, 5> kReplicaStates = {{
    {ReplicaState::kPouring, "pouring"},
    {ReplicaState::kPoured, "poured"},
    {ReplicaState::kGood, "good"},
    {ReplicaState::kFaulty, "faulty"},
    {ReplicaState::kScrapped, "scrapped"},
}};

constexpr std::array<std::pair<ShotState, const char*>, 4> kShotStates = {{
    {ShotState::kJournalled, "journalled"},
    {ShotState::kDone, "done"},
    {ShotState::kShort, "short"},
    {ShotState::kNotStarted, "not_started"},
}};

constexpr std::array<std::pair<SupportState, const char*>, 3> kSupportStates = {{
    {SupportState::kPrinting, "printing"},
    {SupportState::kPrinted, "printed"},
    {SupportState::kInterrupted, "interrupted"},
}};

constexpr std::array<std::pair<PromptKind, const char*>, 6> kPromptKinds = {{
    {PromptKind::kPrepare, "prepare"},
    {PromptKind::kDemold, "demold"},
    {PromptKind::kMoldChange, "mold_change"},
    {PromptKind::kRefill, "refill"},
    {PromptKind::kFault, "fault"},
    {PromptKind::kBedClear, "bed_clear"},
}};

}  // namespace

int Batch::count(ReplicaState state) const {
  int n = 0;
  for (const auto& [id, replica] : replicas)
    if (replica.state == state) ++n;
  return n;
}

const char* to_string(TrayPhase phase) {
  return name_of(kTrayPhases, phase);
}
std::optional<TrayPhase> parse_tray_phase(const std::string& text) {
  return parse_name(kTrayPhases, text);
}
const char* to_string(ReplicaState state) {
  return name_of(kReplicaStates, state);
}
std::optional<ReplicaState> parse_replica_state(const std::string& text) {
  return parse_name(kReplicaStates, text);
}
const char* to_string(ShotState state) {
  return name_of(kShotStates, state);
}
std::optional<ShotState> parse_shot_state(const std::string& text) {
  return parse_name(kShotStates, text);
}
const char* to_string(PromptKind kind) {
  return name_of(kPromptKinds, kind);
}
std::optional<PromptKind> parse_prompt_kind(const std::string& text) {
  return parse_name(kPromptKinds, text);
}
const char* to_string(SupportState state) {
  return name_of(kSupportStates, state);
}
std::optional<SupportState> parse_support_state(const std::string& text) {
  return parse_name(kSupportStates, text);
}

}  // namespace flexcast::cell
