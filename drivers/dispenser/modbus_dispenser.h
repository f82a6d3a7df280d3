#pragma once
// The Dispenser over Modbus, on firmware_protocols' register map (dispenser_registers.h).
//
// A shot, poured exactly once:
//
//   read the status ─ id < last ─► kShotIdUsed (names the device's last id)
//        │          ─ id = last ─► already executed (nothing written; wait for its end)
//        │          ─ a reservoir holds less than its part ─► kNotEnoughResin (nothing written)
//        ▼
//   write set points (ratio, volume, flow, shot_id)       idempotent: bus retries allowed
//        ▼
//   write START ───────────────────── one attempt, never retried blindly
//     ├─ ok ───────────────────────────────────────────────► wait for the end
//     ├─ timeout / lost reply ─► read back last_shot_id and state (bus retries allowed)
//     │     ├─ last_shot_id ≥ id: it started ──────────────► wait for the end
//     │     └─ not started ─► START again (≤ start_attempts) ─┘
//     └─ exception ─► alarm / busy: fail (kDeviceAlarm / kBusy)
//   wait for the end: poll until idle with last_shot_id = id: the whole volume (ok) or less
//                     (kShortShot: stopped), or alarm (kDeviceAlarm), every one with the volume
//                     dispensed; or the time limit: STOP written, state read (kTimeout)
//
// Purge and prime: read the totals ─► write the volume ─► PURGE (one attempt; a lost reply is
// settled by reading back state and totals, as START) ─► wait for idle; ok only when the totals
// grew by the volume (seen purging or not), kShortShot when by less, kTimeout when not at all.
//
// Activation: identity ─► status: a latched watchdog alarm is reported (kAlarm naming the shot
// it cut short, interrupted_shot()) and cleared ─► watchdog armed ─► polling.
// Keep-alive: the state is polled every poll_interval_s, which also feeds the device's
// communication watchdog (armed with watchdog_ms at activation, disarmed at deactivation).
// Alarms (bits that stop the pump) raise kAlarm/kAlarmCleared; the reservoir-low bits raise
// kWarning/kWarningCleared only.

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <memory>
#include <optional>

#include "drivers/device_clock.h"
#include "drivers/dispenser/dispenser.h"
#include "drivers/modbus/modbus_bus.h"

namespace flexcast::drivers {

/// Configuration of a Modbus dispenser.
struct ModbusDispenserOptions {
  int slave_id = 1;                    ///< Modbus slave (unit) id
  double poll_interval_s = 0.25;       ///< keep-alive and state polling period, s
  int watchdog_ms = 2000;              ///< device communication watchdog, ms (0 = off)
  int start_attempts = 3;              ///< START writes allowed when their replies are lost
  double prime_time_s = 1.0;           ///< device priming time assumed for the time limit, s
  double shot_time_margin_s = 5.0;     ///< slack on volume / flow before a shot times out, s
  double short_tolerance = 0.005;      ///< a shot short by more than this share is kShortShot
  double purge_flow_ml_per_s = 1.0;    ///< slowest purge flow assumed for its time limit, mL/s
  const DeviceClock* clock = nullptr;  ///< device time of deadlines and snapshots (null: steady)
};

/// Dispenser on a Modbus bus.
class ModbusDispenser final : public Dispenser {
 public:
  /// A dispenser on `bus` (which must outlive it); handlers run on `io`.
  ModbusDispenser(boost::asio::io_context& io, ModbusBus& bus,
                  const ModbusDispenserOptions& options);
  ~ModbusDispenser() override;

  ReturnType configure() override;
  void activate(CompletionHandler done) override;
  void deactivate() override;
  /// Disarms the watchdog and reads it back, then stops polling; `done` gets an error (and a
  /// kAlarm event is raised) when the disarm is not confirmed.
  void deactivate(CompletionHandler done);
  void shot(const ShotRequest& request, ShotHandler done) override;
  void prime(double volume_ml, CompletionHandler done) override;
  void purge(double volume_ml, CompletionHandler done) override;
  void clear_alarms(CompletionHandler done) override;
  void stop(CompletionHandler done) override;
  void refresh(DispenserStatusHandler done) override;
  DispenserStatus read() const override { return status_; }
  void set_event_handler(EventHandler handler) override { on_event_ = std::move(handler); }
  void refill(ResinPart part, double volume_ml, CompletionHandler done) override;
  std::optional<ShotResult> interrupted_shot() const override { return interrupted_shot_; }

 private:
  struct ShotJob;
  void poll();
  void schedule_poll();
  void apply_status(const DispenserStatus& status);
  void write_command(std::uint16_t command, CompletionHandler done, bool urgent = false);
  void activate_checked(CompletionHandler done);
  void clear_latched_watchdog(const DispenserStatus& s, CompletionHandler next);
  void arm_and_start(CompletionHandler done);
  void shot_checked(std::shared_ptr<ShotJob> job, const DispenserStatus& s);
  void job_start(std::shared_ptr<ShotJob> job);
  void job_readback(std::shared_ptr<ShotJob> job);
  static bool has_started(const ShotJob& job, const DispenserStatus& s);
  void job_wait(std::shared_ptr<ShotJob> job);
  void wait_again(std::shared_ptr<ShotJob> job);
  bool shot_progress(const std::shared_ptr<ShotJob>& job, const DispenserStatus& s);
  void shot_ended(std::shared_ptr<ShotJob> job, const DispenserStatus& s);
  void stop_after_timeout(std::shared_ptr<ShotJob> job);
  bool purge_progress(const std::shared_ptr<ShotJob>& job, const DispenserStatus& s);
  void purge_ended(std::shared_ptr<ShotJob> job, const DispenserStatus& s);
  void emit(EventKind kind, std::string message);
  const DeviceClock& clock() const;
  void set_deadline(ShotJob& job, double device_s, double margin_s) const;
  bool past_deadline(const ShotJob& job) const;

  boost::asio::io_context& io_;
  ModbusBus& bus_;
  ModbusDispenserOptions options_;
  boost::asio::steady_timer poll_timer_;
  bool active_ = false;
  bool poll_in_flight_ = false;
  bool shot_running_ = false;
  int waits_running_ = 0;  // shots and purges whose end is being polled for
  bool offline_reported_ = false;
  DispenserStatus status_;
  std::optional<ShotResult> interrupted_shot_;
  EventHandler on_event_;
  std::shared_ptr<bool> alive_ = std::make_shared<bool>(true);
};

}  // namespace flexcast::drivers
