#pragma once
// The simulated tilt table behind modbus/tilt_registers.h: trapezoidal moves within speed and
// acceleration limits, sinusoidal rocking programs, homing, stop, e-stop and drive faults.
// State machine: see tilt_registers.h.

#include <cstdint>
#include <functional>
#include <optional>
#include <random>
#include <string>

#include "firmware_protocols/modbus/tilt_registers.h"
#include "sim/fault_spec.h"
#include "sim/modbus/modbus_device.h"

namespace flexcast::sim {

/// One motion, as logged to tilt_moves.csv.
struct TiltMoveRecord {
  long index = 0;       ///< 1-based count of motions since start (homing included)
  std::string kind;     ///< move, rock, home
  double from_deg = 0;  ///< angle at the start, °
  double to_deg = 0;    ///< angle at the end, °
  double start_s = 0;   ///< device time of the command, s
  double end_s = 0;     ///< device time the motion ended, s
  std::string result;   ///< done, stopped, estop, fault
};

/// Configuration of the simulated tilt table.
struct TiltOptions {
  double homing_speed_deg_s = 10;                      ///< speed of the reference search, °/s
  double homing_extra_s = 1;                           ///< switch approach and back-off, s
  std::uint64_t seed = 1;                              ///< random stream of the faults
  TiltFaults faults;                                   ///< injected faults
  std::function<void(const TiltMoveRecord&)> on_move;  ///< called when a motion ends
};

/// The simulated tilt table.
class TiltTable final : public ModbusDevice {
 public:
  /// Starts idle, not homed, at 0°.
  explicit TiltTable(const TiltOptions& options = {});
  void advance(const SimTime& now) override;
  bool drop_response() override;
  modbus::RegisterTable table() const override { return modbus::tilt::kRegisters; }
  /// Current state.
  modbus::tilt::State state() const { return state_; }

 protected:
  std::int64_t read_value(const modbus::RegisterSpec& spec) const override;
  modbus::ExceptionCode write_value(const modbus::RegisterSpec& spec, std::int64_t raw,
                                    const SimTime& now) override;

 private:
  // Times in whole simulator ticks (sim_clock.h): a rock's cycles are counted exactly.
  struct Motion {
    std::string kind;
    SimTicks start = 0, duration = 0;
    double from_deg = 0, to_deg = 0;
    double speed = 0, accel = 0;  // move: limits, °/s and °/s²
    double amplitude = 0;         // rock, °
    SimTicks period = 1;          // rock
    int cycles = 0;
    SimTicks fault_at = -1;  // device time of an injected drive fault (-1: none)
  };
  modbus::ExceptionCode command(std::int64_t value, const SimTime& now);
  void begin(Motion motion, bool counts_as_move);
  void end(SimTicks at, modbus::tilt::State next, const std::string& result);
  double angle_at(SimTicks t) const;
  double velocity_at(SimTicks t) const;

  TiltOptions options_;
  std::mt19937_64 rng_;
  modbus::tilt::State state_ = modbus::tilt::State::kIdle;
  bool homed_ = false;
  modbus::tilt::FaultCode fault_ = modbus::tilt::FaultCode::kNone;
  double angle_deg_ = 0;
  std::uint32_t move_counter_ = 0;
  long motions_ = 0;
  long moves_ = 0;
  std::optional<Motion> motion_;
  SimTicks now_ = 0;  // device time of the last advance()
  std::int64_t target_ = 0, speed_ = 3000, accel_ = 9000;
  std::int64_t rock_amplitude_ = 500, rock_period_ms_ = 2000, rock_cycles_ = 10;
  std::int64_t rock_cycles_done_ = 0;
};

}  // namespace flexcast::sim
