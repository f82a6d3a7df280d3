#pragma once
// The simulated two-component resin dispenser behind modbus/dispenser_registers.h: flow-rate
// limited shots after a priming phase, reservoirs that drain, mix-head pressure from the flow,
// alarms, purge, the communication watchdog, and non-volatile counters kept in a file.
// State machine: see dispenser_registers.h.

#include <cstdint>
#include <functional>
#include <optional>
#include <random>
#include <string>

#include "firmware_protocols/modbus/dispenser_registers.h"
#include "sim/fault_spec.h"
#include "sim/modbus/modbus_device.h"

namespace flexcast::sim {

/// One executed shot, as logged to dispenser_shots.csv.
struct ShotRecord {
  std::uint32_t shot_id = 0;  ///< host-chosen id
  double a_ul = 0;            ///< component A delivered, µL
  double b_ul = 0;            ///< component B delivered, µL
  double start_s = 0;         ///< device time of the start command, s
  double end_s = 0;           ///< device time the pumps stopped, s
  std::string result;         ///< done, stopped, stall, overpressure, empty, watchdog, ratio
};

/// Configuration of the simulated dispenser.
struct DispenserOptions {
  double time_scale = 1;                ///< device seconds per wall second (for the watchdog)
  double reservoir_capacity_ml = 5000;  ///< full reservoir, mL (low alarm below 5 %)
  double prime_s = 0.5;                 ///< priming time before dosing, device s
  double base_pressure_bar = 0.5;       ///< pressure at zero flow while pumping, bar
  double pressure_bar_per_ml_s = 0.25;  ///< pressure rise per mL/s of flow, bar
  std::string nv_path;                  ///< file holding the non-volatile counters ("" = none)
  std::uint64_t seed = 1;               ///< random stream of the faults
  DispenserFaults faults;               ///< injected faults
  std::function<void(const ShotRecord&)> on_shot;  ///< called when a shot ends
};

/// The simulated dispenser.
class ResinDispenser final : public ModbusDevice {
 public:
  /// Starts idle with full set points at their defaults; loads the counters from nv_path.
  explicit ResinDispenser(const DispenserOptions& options = {});
  void advance(const SimTime& now) override;
  bool drop_response() override;
  modbus::RegisterTable table() const override { return modbus::dispenser::kRegisters; }
  /// Current state.
  modbus::dispenser::State state() const { return state_; }

 protected:
  std::int64_t read_value(const modbus::RegisterSpec& spec) const override;
  modbus::ExceptionCode write_value(const modbus::RegisterSpec& spec, std::int64_t raw,
                                    const SimTime& now) override;
  void on_request(const SimTime& now) override;

 private:
  struct Operation {
    bool is_shot = true;
    std::uint32_t shot_id = 0;
    double start_s = 0, dose_start_s = 0;
    double target_ul = 0;  // A+B
    double flow_a_ul_s = 0, flow_b_ul_s = 0;
    double reservoir_a_at_dose = 0, reservoir_b_at_dose = 0;
    double stall_at_ul = -1;  // A+B delivered when the motor stalls
    bool ratio_error = false;
  };
  modbus::ExceptionCode command(std::int64_t value, const SimTime& now);
  modbus::ExceptionCode refill(double& reservoir_ul);
  void start_operation(bool is_shot, const SimTime& now);
  void finish(double at_s, std::uint16_t alarm, const std::string& result);
  void delivered(double at_s, double& a_ul, double& b_ul) const;
  double dose_pressure_bar() const;
  void save_nv() const;
  void load_nv();

  DispenserOptions options_;
  std::mt19937_64 rng_;
  modbus::dispenser::State state_ = modbus::dispenser::State::kIdle;
  std::uint16_t latched_alarms_ = 0;
  std::uint32_t last_shot_id_ = 0;
  std::uint32_t shot_counter_ = 0;
  double total_a_ul_ = 0, total_b_ul_ = 0;
  double reservoir_a_ul_ = 0, reservoir_b_ul_ = 0;
  double last_shot_ul_ = 0;
  std::int64_t ratio_a_ = 100, ratio_b_ = 100;
  std::int64_t shot_volume_ul_ = 10000, flow_ul_s_ = 5000, shot_id_ = 0;
  std::int64_t purge_volume_ul_ = 5000, watchdog_ms_ = 0;
  std::int64_t refill_volume_ul_ = 1000000;
  std::optional<Operation> op_;
  long shots_started_ = 0;
  double now_s_ = 0;
  SimTicks last_request_wall_ticks_ = 0;
};

}  // namespace flexcast::sim
