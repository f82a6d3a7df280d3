#include "cell/batch/packml.h"

#include <array>
#include <utility>

#include "cell/batch/enum_names.h"

namespace flexcast::cell {
namespace {

using S = PackmlState;
using C = PackmlCommand;

constexpr std::array<std::pair<S, const char*>, 13> kStateNames = {{
    {S::kIdle, "Idle"},
    {S::kStarting, "Starting"},
    {S::kExecute, "Execute"},
    {S::kHolding, "Holding"},
    {S::kHeld, "Held"},
    {S::kSuspending, "Suspending"},
    {S::kSuspended, "Suspended"},
    {S::kStopping, "Stopping"},
    {S::kStopped, "Stopped"},
    {S::kAborting, "Aborting"},
    {S::kAborted, "Aborted"},
    {S::kResetting, "Resetting"},
    {S::kComplete, "Complete"},
}};

constexpr std::array<std::pair<C, const char*>, 7> kCommandNames = {{
    {C::kStart, "start"},
    {C::kHold, "hold"},
    {C::kUnhold, "unhold"},
    {C::kSuspend, "suspend"},
    {C::kStop, "stop"},
    {C::kAbort, "abort"},
    {C::kReset, "reset"},
}};

bool stoppable(S s) {
  return s == S::kStarting || s == S::kExecute || s == S::kHolding || s == S::kHeld ||
         s == S::kSuspending || s == S::kSuspended;
}

}  // namespace

std::optional<PackmlState> command_target(PackmlState state, PackmlCommand command) {
  switch (command) {
    case C::kStart:
      if (state == S::kIdle) return S::kStarting;
      break;
    case C::kHold:
      if (state == S::kExecute || state == S::kSuspended) return S::kHolding;
      break;
    case C::kUnhold:
      if (state == S::kHeld || state == S::kSuspended) return S::kExecute;
      break;
    case C::kSuspend:
      if (state == S::kExecute) return S::kSuspending;
      break;
    case C::kStop:
      if (stoppable(state)) return S::kStopping;
      break;
    case C::kAbort:
      if (state != S::kAborting && state != S::kAborted) return S::kAborting;
      break;
    case C::kReset:
      if (state == S::kComplete || state == S::kStopped || state == S::kAborted)
        return S::kResetting;
      break;
  }
  return std::nullopt;
}

std::optional<PackmlState> state_complete(PackmlState state) {
  switch (state) {
    case S::kStarting:
      return S::kExecute;
    case S::kHolding:
      return S::kHeld;
    case S::kSuspending:
      return S::kSuspended;
    case S::kStopping:
      return S::kStopped;
    case S::kAborting:
      return S::kAborted;
    case S::kResetting:
      return S::kIdle;
    default:
      return std::nullopt;
  }
}

bool is_active(PackmlState state) {
  return state == S::kStarting || state == S::kExecute || state == S::kHolding ||
         state == S::kHeld || state == S::kSuspending || state == S::kSuspended;
}

bool blocks_new_steps(PackmlState state) {
  return state != S::kStarting && state != S::kExecute;
}

const char* to_string(PackmlState state) {
  return name_of(kStateNames, state);
}

std::optional<PackmlState> parse_state(const std::string& text) {
  return parse_name(kStateNames, text);
}

std::optional<PackmlCommand> parse_command(const std::string& text) {
  return parse_name(kCommandNames, text);
}

const char* to_string(PackmlCommand command) {
  return name_of(kCommandNames, command);
}

}  // namespace flexcast::cell
