#pragma once
// The batch as ISA-88 sees it: one procedure (make `target` good replicas of a job) made of unit
// procedures — print one support per mold, then casting cycles of each tray — whose operations
// are the phases of a tray (TrayPhase). The journal (journal/batch_store.h) keeps all of this;
// the controller holds the live copy.
//
// A tray's casting cycle:
//
//   Supports ─► MoldChange? ─► Prepare (prompt) ─► Pour (one shot per mold) ─► Rock (home, program)
//      ▲            (wear limit reached: prompt)                                          │
//      │                                                                                   ▼
//   Idle ◄─(nothing left to cast)── Demold (a good/faulty prompt per replica) ◄── Cure (demold_s)
//                                       └─(more replicas needed)──► MoldChange? / Prepare …

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "cell/batch/job.h"
#include "cell/batch/packml.h"

namespace flexcast::cell {

/// Where a tray is in its casting cycle.
enum class TrayPhase { kSupports, kMoldChange, kPrepare, kPour, kRock, kCure, kDemold, kIdle };

/// What became of a replica.
enum class ReplicaState {
  kPouring,   ///< its shot is journalled and may be running
  kPoured,    ///< its shot is done; rocking and curing
  kGood,      ///< demolded and judged good
  kFaulty,    ///< demolded and judged faulty
  kScrapped,  ///< lost: short shot, e-stop, abort
};

/// What became of a shot.
enum class ShotState {
  kJournalled,  ///< written before the set points; the result is not known yet
  kDone,        ///< poured in full
  kShort,       ///< cut short (alarm, stall, crash): its replica is scrapped
  kNotStarted,  ///< the device never started it (id consumed by the journal only)
};

/// What became of a support print.
enum class SupportState {
  kPrinting,     ///< streaming (journalled before the first line)
  kPrinted,      ///< in the inventory
  kInterrupted,  ///< cut off mid-way: reprinted, never resumed blindly
};

/// One replica.
struct Replica {
  std::int64_t id = 0;                          ///< journal id
  int slot = 0;                                 ///< mold slot
  int tray = 0;                                 ///< tray index
  int cycle = 0;                                ///< the tray's cycle number
  std::uint32_t shot_id = 0;                    ///< the dispenser shot that filled it
  ReplicaState state = ReplicaState::kPouring;  ///< what became of it
  double poured_s = 0;                          ///< cell time its shot ended, s
  std::string note;                             ///< why it was scrapped
};

/// One shot.
struct Shot {
  std::uint32_t id = 0;                      ///< dispenser shot id (from the journal)
  std::int64_t replica_id = 0;               ///< the replica it fills
  double volume_ml = 0;                      ///< requested A+B, mL
  ShotState state = ShotState::kJournalled;  ///< outcome
  double dispensed_ml = 0;                   ///< A+B the device reports, mL
  double started_s = 0;                      ///< cell time journalled, s
  double finished_s = 0;                     ///< cell time the result was journalled, s
};

/// One support print in the inventory.
struct Support {
  std::int64_t id = 0;                           ///< journal id
  std::string gcode_hash;                        ///< support.gcode hash it was printed from
  SupportState state = SupportState::kPrinting;  ///< where it is
  int slot = -1;                                 ///< mold slot it holds, -1 when free
};

/// One mold slot of the batch.
struct Mold {
  int slot = 0;                 ///< 0-based slot
  std::int64_t support_id = 0;  ///< its support (0 = none yet)
  int casts = 0;                ///< casts since this mold was fitted
  int generation = 1;           ///< molds fitted in this slot (a retired one is replaced)
};

/// What an operator prompt asks for.
enum class PromptKind {
  kPrepare,     ///< prepare, seal and seat the molds of a tray
  kDemold,      ///< demold one replica and judge it good or faulty
  kMoldChange,  ///< a mold reached its wear limit: fit a new one on its support
  kRefill,      ///< a reservoir is too low for the next shot
  kFault,       ///< a device alarm, fault or lost link to fix before unhold
  kBedClear,    ///< take the last print off the printer's bed before the next support prints
};

/// An operator prompt.
struct Prompt {
  std::int64_t id = 0;                     ///< journal id (the API's prompt id)
  PromptKind kind = PromptKind::kPrepare;  ///< what it asks for
  std::string text;                        ///< for people
  std::vector<int> molds;                  ///< mold slots it concerns
  std::vector<std::string> buttons;        ///< answers allowed ("confirm"; "good", "faulty")
  int tray = -1;                           ///< tray it belongs to (-1 = none)
  std::int64_t replica_id = 0;             ///< replica it judges (demold)
  bool open = true;                        ///< not answered yet
  std::string answer;                      ///< the answer given
  double created_s = 0;                    ///< cell time raised, s
  double answered_s = 0;                   ///< cell time answered, s
};

/// One tray: the molds rocked together.
struct Tray {
  int index = 0;                           ///< tray number
  std::vector<int> slots;                  ///< its mold slots
  TrayPhase phase = TrayPhase::kSupports;  ///< casting-cycle phase
  int cycle = 0;                           ///< cycles begun
  std::vector<int> cycle_slots;            ///< slots cast in the current cycle
  std::vector<std::int64_t> replicas;      ///< replicas of the current cycle
  double first_pour_s = 0;                 ///< cell time of the cycle's first shot, s
  double last_pour_s = 0;                  ///< cell time the cycle's last shot ended, s
  bool rock_started = false;               ///< the rock command was journalled
  std::uint32_t rock_counter_before = 0;   ///< table move counter before the rock command
};

/// A batch.
struct Batch {
  std::int64_t id = 0;                       ///< journal id
  Job job;                                   ///< the job folder
  int target = 0;                            ///< good replicas wanted
  int mold_count = 0;                        ///< molds used
  PackmlState state = PackmlState::kIdle;    ///< PackML state
  std::vector<Mold> molds;                   ///< one per slot
  std::vector<Tray> trays;                   ///< trays of tray_capacity molds
  std::map<std::int64_t, Replica> replicas;  ///< every replica
  std::map<std::uint32_t, Shot> shots;       ///< every shot
  std::map<std::int64_t, Prompt> prompts;    ///< every prompt (open and answered)
  double created_s = 0;                      ///< cell time of submit, s
  double started_s = -1;                     ///< cell time of the first start, s (-1 = never)
  double finished_s = -1;                    ///< cell time it completed, stopped or aborted, s
  std::string hold_reason;                   ///< why it is Held or Suspended, for people

  /// Replicas in `state`.
  int count(ReplicaState state) const;
  /// Replicas poured or being poured that are not judged yet.
  int in_progress() const { return count(ReplicaState::kPouring) + count(ReplicaState::kPoured); }
  /// Good replicas still to start.
  int still_needed() const { return target - count(ReplicaState::kGood) - in_progress(); }
};

/// "supports", "prepare", ...
const char* to_string(TrayPhase phase);
/// Parses to_string(TrayPhase).
std::optional<TrayPhase> parse_tray_phase(const std::string& text);
/// "pouring", "good", ...
const char* to_string(ReplicaState state);
/// Parses to_string(ReplicaState).
std::optional<ReplicaState> parse_replica_state(const std::string& text);
/// "journalled", "done", ...
const char* to_string(ShotState state);
/// Parses to_string(ShotState).
std::optional<ShotState> parse_shot_state(const std::string& text);
/// "printing", "printed", "interrupted".
const char* to_string(SupportState state);
/// "prepare", "demold", ...
const char* to_string(PromptKind kind);
/// Parses to_string(PromptKind).
std::optional<PromptKind> parse_prompt_kind(const std::string& text);
/// Parses to_string(SupportState).
std::optional<SupportState> parse_support_state(const std::string& text);

}  // namespace flexcast::cell
