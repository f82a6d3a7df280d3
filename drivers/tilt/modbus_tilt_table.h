#pragma once
// The TiltTable over Modbus, on firmware_protocols' register map (tilt_registers.h).
//
// A motion (home, move, rock):
//   read move_counter ─► write set points (retried) ─► write command (one attempt)
//     ├─ ok ─► wait: poll until the state leaves homing/moving/rocking
//     │          idle ─► ok · fault ─► kDeviceAlarm (event kFault) · e-stopped ─► kAborted
//     ├─ lost reply ─► read back state and move_counter: in motion or counter advanced ─► wait
//     │                 else command again (≤ command_attempts)
//     └─ exception 4 (not homed / latched) ─► kRejected · 6 (busy) ─► kBusy
// State is polled every poll_interval_s; a fault seen by polling is raised as an event.

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <memory>

#include "drivers/device_clock.h"
#include "drivers/modbus/modbus_bus.h"
#include "drivers/tilt/tilt_table.h"

namespace flexcast::drivers {

/// Configuration of a Modbus tilt table.
struct ModbusTiltTableOptions {
  int slave_id = 2;                    ///< Modbus slave (unit) id
  double poll_interval_s = 0.2;        ///< state polling period, s
  double speed_deg_per_s = 30;         ///< speed limit of moves, °/s
  double accel_deg_per_s2 = 90;        ///< acceleration limit, °/s²
  int command_attempts = 3;            ///< command writes allowed when their replies are lost
  double motion_time_margin_s = 10;    ///< slack on the expected motion time, s
  const DeviceClock* clock = nullptr;  ///< device time of deadlines and snapshots (null: steady)
};

/// Tilt table on a Modbus bus.
class ModbusTiltTable final : public TiltTable {
 public:
  /// A table on `bus` (which must outlive it); handlers run on `io`.
  ModbusTiltTable(boost::asio::io_context& io, ModbusBus& bus,
                  const ModbusTiltTableOptions& options);
  ~ModbusTiltTable() override;

  ReturnType configure() override;
  void activate(CompletionHandler done) override;
  void deactivate() override;
  void home(CompletionHandler done) override;
  void move_to(double angle_deg, CompletionHandler done) override;
  void rock(const RockProgram& program, CompletionHandler done) override;
  void stop(CompletionHandler done) override;
  void emergency_stop(CompletionHandler done) override;
  void clear(CompletionHandler done) override;
  void refresh(TiltStatusHandler done) override;
  TiltStatus read() const override { return status_; }
  void set_event_handler(EventHandler handler) override { on_event_ = std::move(handler); }

 private:
  struct Motion;
  void run_motion(std::uint16_t command,
                  std::vector<std::pair<std::uint16_t, std::int64_t>> set_points, double expected_s,
                  CompletionHandler done);
  void send_command(std::shared_ptr<Motion> motion);
  void readback(std::shared_ptr<Motion> motion);
  void wait(std::shared_ptr<Motion> motion);
  void stop_after_timeout(std::shared_ptr<Motion> motion);
  void schedule_poll();
  void apply_status(const TiltStatus& status);
  void emit(EventKind kind, std::string message);
  const DeviceClock& clock() const;
  bool past_deadline(const Motion& motion) const;

  boost::asio::io_context& io_;
  ModbusBus& bus_;
  ModbusTiltTableOptions options_;
  boost::asio::steady_timer poll_timer_;
  bool active_ = false;
  bool poll_in_flight_ = false;
  bool offline_reported_ = false;
  bool motion_running_ = false;
  TiltStatus status_;
  EventHandler on_event_;
  std::shared_ptr<bool> alive_ = std::make_shared<bool>(true);
};

}  // namespace flexcast::drivers
