#pragma once
// The batch's PackML state machine (ISA-TR88.00.02), the states and commands the cell uses.
// Commands move a batch out of a wait state; the acting states (…ing) end on their own when the
// controller has finished the work they stand for (state_complete()).
//
//               reset                     start
//   ┌────────► Resetting ──► Idle ───────────────► Starting ──► Execute ──(target reached)──►
//   Complete │                                                  ▲           │  │ │ unhold    │ hold
//   │  │ suspend / device alarm / low resin │                  Held ◄── Holding
//   ◄──────────────┼───────────┘  │ │                   └────────────────────────────► │ ▼ │
//   Suspended ◄── Suspending ◄──────┼──────────────┘ │                   └───── unhold
//   ────────────────►┘ (Execute again) │   stop (from Starting, Execute, Holding, Held, Suspending,
//   Suspended) ─► Stopping ─► Stopped │   abort / e-stop (from any state but Aborting, Aborted)
//   ──────────────► Aborting ─► Aborted └── reset from Complete, Stopped, Aborted
//
// A batch that was running when celld died comes back Held (controller recovery), never Execute.

#include <optional>
#include <string>

namespace flexcast::cell {

/// PackML states of a batch.
enum class PackmlState {
  kIdle,        ///< a batch is loaded (or none) and nothing runs
  kStarting,    ///< devices checked, table homed, mixer primed
  kExecute,     ///< the batch runs
  kHolding,     ///< an operator hold: in-flight steps finish, nothing new starts
  kHeld,        ///< held; unhold continues
  kSuspending,  ///< an external cause (alarm, low resin, link): in-flight steps finish
  kSuspended,   ///< suspended until the cause is fixed and the operator unholds
  kStopping,    ///< an orderly stop: in-flight steps finish, the print is cancelled
  kStopped,     ///< stopped; reset closes the batch
  kAborting,    ///< emergency stop sent; poured molds scrapped
  kAborted,     ///< aborted; reset closes the batch
  kResetting,   ///< alarms cleared, the batch closed
  kComplete,    ///< the target of good replicas is reached
};

/// Operator commands.
enum class PackmlCommand { kStart, kHold, kUnhold, kSuspend, kStop, kAbort, kReset };

/// The state a command leads to, or nullopt when it is not allowed in `state`.
std::optional<PackmlState> command_target(PackmlState state, PackmlCommand command);
/// The state an acting state ends in once its work is done (nullopt for wait states).
std::optional<PackmlState> state_complete(PackmlState state);
/// True for the states in which steps are running or finishing (a crash there means recovery).
bool is_active(PackmlState state);
/// True for the states in which no new step may start (all but Starting and Execute).
bool blocks_new_steps(PackmlState state);
/// "Execute", "Held", ... (PackML spelling).
const char* to_string(PackmlState state);
/// Parses a state name as to_string() writes it.
std::optional<PackmlState> parse_state(const std::string& text);
/// Parses "start", "hold", ... (lower case).
std::optional<PackmlCommand> parse_command(const std::string& text);
/// "start", "hold", ...
const char* to_string(PackmlCommand command);

}  // namespace flexcast::cell
