#include "drivers/emergency_stop.h"

#include <chrono>
#include <memory>

namespace flexcast::drivers {

void emergency_stop_all(const EmergencyStopTargets& targets,
                        std::function<void(const EmergencyStopReport&)> done) {
  struct State {
    EmergencyStopReport report;
    int pending = 0;
    std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
    std::function<void(const EmergencyStopReport&)> done;
  };
  auto state = std::make_shared<State>();
  state->done = std::move(done);
  auto leg_done = [state](EmergencyStopLeg& leg) {
    return [state, &leg](std::error_code ec) {
      const auto now = std::chrono::steady_clock::now();
      leg.error = ec;
      leg.latency_ms = std::chrono::duration<double, std::milli>(now - state->start).count();
      if (--state->pending == 0) {
        state->report.total_ms =
            std::chrono::duration<double, std::milli>(now - state->start).count();
        if (state->done) state->done(state->report);
      }
    };
  };
  // Count every leg first so an early completion cannot finish the report.
  state->report.printer.attempted = targets.printer != nullptr;
  state->report.dispenser.attempted = targets.dispenser != nullptr;
  state->report.tilt.attempted = targets.tilt != nullptr;
  state->pending = int(targets.printer != nullptr) + int(targets.dispenser != nullptr) +
                   int(targets.tilt != nullptr);
  if (state->pending == 0) {
    if (state->done) state->done(state->report);
    return;
  }
  if (targets.printer) targets.printer->emergency_stop(leg_done(state->report.printer));
  if (targets.dispenser) targets.dispenser->stop(leg_done(state->report.dispenser));
  if (targets.tilt) targets.tilt->emergency_stop(leg_done(state->report.tilt));
}

}  // namespace flexcast::drivers
