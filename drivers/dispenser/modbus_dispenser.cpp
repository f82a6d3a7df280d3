#include "drivers/dispenser/modbus_dispenser.h"

#include <boost/asio/post.hpp>
#include <chrono>
#include <cmath>

#include "drivers/dispenser/volume_text.h"
#include "firmware_protocols/modbus/dispenser_registers.h"

namespace flexcast::drivers {
namespace {

namespace d = modbus::dispenser;
using Clock = std::chrono::steady_clock;

// Registers polled in one read: 0..20 (identity, state, counters, levels, shot, capacity).
constexpr std::uint16_t kBlockCount = d::kReservoirCapacityUl + 2;

const modbus::RegisterSpec& spec(std::uint16_t address) {
  return *modbus::find_register(modbus::RegisterTable(d::kRegisters), address);
}

// The raw value of the register at `address` in a block read from `base`.
std::int64_t raw_at(const std::vector<std::uint16_t>& words, std::uint16_t address,
                    std::uint16_t base = 0) {
  return modbus::decode(spec(address).type, &words[address - base]);
}

// The value of the register at `address` in `unit`, scaled by its RegisterSpec.
double value_at(const std::vector<std::uint16_t>& words, std::uint16_t address,
                std::string_view unit) {
  return modbus::value_in(spec(address), raw_at(words, address), unit);
}

std::vector<std::string> bit_names(std::uint16_t bits) {
  static const std::pair<std::uint16_t, const char*> kNames[] = {
      {d::kAlarmReservoirALow, "reservoir A low"},  {d::kAlarmReservoirBLow, "reservoir B low"},
      {d::kAlarmOverpressure, "overpressure"},      {d::kAlarmRatioDeviation, "ratio deviation"},
      {d::kAlarmMotorStall, "motor stall"},         {d::kAlarmAirInLine, "air in line"},
      {d::kAlarmWatchdog, "communication watchdog"}};
  std::vector<std::string> names;
  for (const auto& [bit, name] : kNames) {
    if (bits & bit) names.emplace_back(name);
  }
  return names;
}

std::string join(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& n : names) text += (text.empty() ? "" : ", ") + n;
  return text;
}

DispenserState to_state(std::uint16_t raw) {
  switch (static_cast<d::State>(raw)) {
    case d::State::kIdle:
      return DispenserState::kIdle;
    case d::State::kPriming:
      return DispenserState::kPriming;
    case d::State::kDosing:
      return DispenserState::kDosing;
    case d::State::kPurging:
      return DispenserState::kPurging;
    case d::State::kAlarm:
      return DispenserState::kAlarm;
  }
  return DispenserState::kAlarm;
}

DispenserStatus decode_status(const std::vector<std::uint16_t>& w,
                              std::chrono::steady_clock::time_point time) {
  DispenserStatus s;
  s.state = to_state(w[d::kState]);
  s.alarm_bits = w[d::kAlarms];
  s.alarms = bit_names(s.alarm_bits & d::kStoppingAlarms);
  s.warnings = bit_names(s.alarm_bits & d::kWarningBits);
  s.last_shot_id = static_cast<std::uint32_t>(raw_at(w, d::kLastShotId));
  s.shot_counter = static_cast<std::uint32_t>(raw_at(w, d::kShotCounter));
  s.total_a_ml = value_at(w, d::kTotalAUl, "mL");
  s.total_b_ml = value_at(w, d::kTotalBUl, "mL");
  s.reservoir_a_ml = value_at(w, d::kReservoirAUl, "mL");
  s.reservoir_b_ml = value_at(w, d::kReservoirBUl, "mL");
  s.pressure_bar = value_at(w, d::kPressureCbar, "bar");
  s.shot_dispensed_ml = value_at(w, d::kShotDispensedUl, "mL");
  s.reservoir_capacity_ml = value_at(w, d::kReservoirCapacityUl, "mL");
  s.time = time;
  return s;
}

// Reads the whole state in one transaction.
void read_status(ModbusBus& bus, int slave, const DeviceClock& clock, DispenserStatusHandler done,
                 ModbusRequestOptions request = {}) {
  bus.read(
      slave, 0, kBlockCount,
      [done, &clock](std::error_code ec, std::vector<std::uint16_t> w) {
        if (ec) return done(ec, {});
        done({}, decode_status(w, clock.now()));
      },
      request);
}

void put(std::vector<std::uint16_t>& words, std::uint16_t base, std::uint16_t address,
         std::int64_t raw) {
  const modbus::RegisterSpec& s = spec(address);
  modbus::encode(s.type, raw, &words[address - base]);
}

}  // namespace

const char* to_string(DispenserState state) {
  switch (state) {
    case DispenserState::kOffline:
      return "offline";
    case DispenserState::kIdle:
      return "idle";
    case DispenserState::kPriming:
      return "priming";
    case DispenserState::kDosing:
      return "dosing";
    case DispenserState::kPurging:
      return "purging";
    case DispenserState::kAlarm:
      return "alarm";
  }
  return "unknown";
}

struct ModbusDispenser::ShotJob {
  bool is_purge = false;
  ShotRequest request;
  ShotResult result;
  ShotHandler done;
  Clock::time_point deadline;     // device time: the pumping should be over
  Clock::time_point slack_until;  // steady time: at least the margin has passed
  bool seen_running = false;
  double totals_before_ml = 0;  // purge: total A+B before it
  std::unique_ptr<boost::asio::steady_timer> timer;
};

const char* to_string(ResinPart part) {
  return part == ResinPart::kA ? "A" : "B";
}

const DeviceClock& ModbusDispenser::clock() const {
  return options_.clock ? *options_.clock : DeviceClock::steady();
}

// The device needs `device_s` of device time; the margin covers the host and the bus (in device
// time, and at least as much wall time, so a fast clock never cuts the bus short).
void ModbusDispenser::set_deadline(ShotJob& job, double device_s, double margin_s) const {
  job.deadline = clock().now() + seconds_duration(device_s + margin_s);
  job.slack_until = Clock::now() + seconds_duration(margin_s);
}

bool ModbusDispenser::past_deadline(const ShotJob& job) const {
  return clock().now() > job.deadline && Clock::now() > job.slack_until;
}

ModbusDispenser::ModbusDispenser(boost::asio::io_context& io, ModbusBus& bus,
                                 const ModbusDispenserOptions& options)
    : io_(io), bus_(bus), options_(options), poll_timer_(io) {}

ModbusDispenser::~ModbusDispenser() {
  *alive_ = false;
  poll_timer_.cancel();
}

ReturnType ModbusDispenser::configure() {
  if (options_.slave_id < modbus::kMinUnitId || options_.slave_id > modbus::kMaxUnitId ||
      !(options_.poll_interval_s > 0) || options_.watchdog_ms < 0 || options_.watchdog_ms > 60000 ||
      options_.start_attempts < 1 || !(options_.short_tolerance >= 0) ||
      !(options_.purge_flow_ml_per_s > 0)) {
    return ReturnType::kBadArgument;
  }
  if (options_.watchdog_ms > 0 && options_.poll_interval_s * 1000 * 2 > options_.watchdog_ms) {
    return ReturnType::kBadArgument;  // polling too slow to keep the watchdog fed
  }
  return ReturnType::kOk;
}

// Posted, never called inline: the handler sees the state the event reports.
void ModbusDispenser::emit(EventKind kind, std::string message) {
  if (!on_event_) return;
  std::weak_ptr<bool> alive = alive_;
  boost::asio::post(
      io_,
      [this, alive, event = DeviceEvent{"dispenser", kind, std::move(message), clock().now()}] {
        if (!alive.expired() && on_event_) on_event_(event);
      });
}

void ModbusDispenser::activate(CompletionHandler done) {
  if (configure() != ReturnType::kOk) {
    boost::asio::post(io_, [done] { done(DriverError::kBadArgument); });
    return;
  }
  std::weak_ptr<bool> alive = alive_;
  bus_.read(options_.slave_id, d::kDeviceType, 2,
            [this, alive, done](std::error_code ec, std::vector<std::uint16_t> w) {
              if (alive.expired()) return;
              if (ec) return done(ec);
              if (w[0] != d::kDeviceTypeValue) return done(DriverError::kWrongDevice);
              activate_checked(done);
            });
}

void ModbusDispenser::activate_checked(CompletionHandler done) {
  std::weak_ptr<bool> alive = alive_;
  read_status(bus_, options_.slave_id, clock(),
              [this, alive, done](std::error_code ec, const DispenserStatus& s) {
                if (alive.expired()) return;
                if (ec) return done(ec);
                if (!(s.alarm_bits & d::kAlarmWatchdog)) return arm_and_start(done);
                clear_latched_watchdog(s, [this, alive, done](std::error_code) {
                  if (!alive.expired()) arm_and_start(done);
                });
              });
}

// The watchdog stopped the pump while no host fed it (the host died): the daemon must learn
// which shot it cut short and how much it poured, then the alarm is cleared.
void ModbusDispenser::clear_latched_watchdog(const DispenserStatus& s, CompletionHandler next) {
  ShotResult cut;
  cut.shot_id = s.last_shot_id;
  cut.dispensed_ml = s.shot_dispensed_ml;
  cut.device_last_shot_id = s.last_shot_id;
  cut.device_state = s.state;
  cut.alarms = s.alarms;
  cut.message =
      "the communication watchdog stopped the dispenser while no host was connected; "
      "last shot " +
      std::to_string(s.last_shot_id) + " dispensed " + ml_text(s.shot_dispensed_ml);
  interrupted_shot_ = cut;
  emit(EventKind::kAlarm, cut.message + "; clearing the alarm");
  std::weak_ptr<bool> alive = alive_;
  write_command(d::kCommandClearAlarm, [this, alive, next](std::error_code ec) {
    if (alive.expired()) return;
    if (ec) emit(EventKind::kAlarm, "dispenser alarm not cleared: " + ec.message());
    next(ec);
  });
}

void ModbusDispenser::arm_and_start(CompletionHandler done) {
  std::weak_ptr<bool> alive = alive_;
  const std::uint16_t watchdog = static_cast<std::uint16_t>(options_.watchdog_ms);
  bus_.write(
      options_.slave_id, d::kWatchdogMs, {watchdog}, [this, alive, done](std::error_code ec) {
        if (alive.expired()) return;
        if (ec) return done(ec);
        read_status(bus_, options_.slave_id, clock(),
                    [this, alive, done](std::error_code ec2, const DispenserStatus& s) {
                      if (alive.expired()) return;
                      if (ec2) return done(ec2);
                      active_ = true;
                      offline_reported_ = false;
                      apply_status(s);
                      emit(EventKind::kConnected, "dispenser " + std::to_string(options_.slave_id) +
                                                      " on " + bus_.endpoint().to_string() +
                                                      " ready");
                      schedule_poll();
                      done({});
                    });
      });
}

void ModbusDispenser::deactivate() {
  deactivate([](std::error_code) {});
}

// The disarm is read back: a watchdog left armed would stop the pump once no host polls.
void ModbusDispenser::deactivate(CompletionHandler done) {
  if (!active_) {
    boost::asio::post(io_, [done] { done({}); });
    return;
  }
  active_ = false;
  poll_timer_.cancel();
  status_.state = DispenserState::kOffline;
  std::weak_ptr<bool> alive = alive_;
  const int slave = options_.slave_id;
  auto report = [this, alive, done](std::error_code ec) {
    if (ec && !alive.expired())
      emit(EventKind::kAlarm, "the dispenser's watchdog could not be disarmed (" + ec.message() +
                                  "): it stops the pump once no host polls it");
    done(ec);
  };
  bus_.write(slave, d::kWatchdogMs, {0}, [this, alive, slave, report](std::error_code ec) {
    if (ec || alive.expired()) return report(ec);
    bus_.read(slave, d::kWatchdogMs, 1,
              [report](std::error_code ec2, std::vector<std::uint16_t> w) {
                if (!ec2 && w[0] != 0) ec2 = DriverError::kProtocolError;
                report(ec2);
              });
  });
}

void ModbusDispenser::schedule_poll() {
  std::weak_ptr<bool> alive = alive_;
  poll_timer_.expires_after(seconds_duration(options_.poll_interval_s));
  poll_timer_.async_wait([this, alive](boost::system::error_code ec) {
    if (ec || alive.expired() || !active_) return;
    poll();
  });
}

void ModbusDispenser::poll() {
  // A shot or purge being waited on reads the status twice as often (and feeds the watchdog):
  // a keep-alive poll beside it would only load the line.
  if (poll_in_flight_ || waits_running_ > 0) return schedule_poll();
  poll_in_flight_ = true;
  std::weak_ptr<bool> alive = alive_;
  read_status(bus_, options_.slave_id, clock(),
              [this, alive](std::error_code ec, const DispenserStatus& s) {
                if (alive.expired()) return;
                poll_in_flight_ = false;
                if (!active_) return;
                if (ec) {
                  if (!offline_reported_) {
                    offline_reported_ = true;
                    status_.state = DispenserState::kOffline;
                    emit(EventKind::kLinkLost, "dispenser not answering: " + ec.message());
                  }
                } else {
                  if (offline_reported_) {
                    // The device may have been power-cycled: arm its watchdog again.
                    offline_reported_ = false;
                    bus_.write(options_.slave_id, d::kWatchdogMs,
                               {static_cast<std::uint16_t>(options_.watchdog_ms)},
                               [](std::error_code) {});
                    emit(EventKind::kReconnected, "dispenser answering again");
                  }
                  apply_status(s);
                }
                schedule_poll();
              },
              {.retry = true, .background = true});
}

void ModbusDispenser::apply_status(const DispenserStatus& s) {
  const std::uint16_t alarms_before = status_.alarm_bits & d::kStoppingAlarms;
  const std::uint16_t alarms_now = s.alarm_bits & d::kStoppingAlarms;
  const std::uint16_t warnings_before = status_.alarm_bits & d::kWarningBits;
  const std::uint16_t warnings_now = s.alarm_bits & d::kWarningBits;
  if (const std::uint16_t raised = alarms_now & ~alarms_before)
    emit(EventKind::kAlarm, "dispenser alarm: " + join(bit_names(raised)));
  if (alarms_before && !alarms_now) emit(EventKind::kAlarmCleared, "dispenser alarms cleared");
  if (const std::uint16_t raised = warnings_now & ~warnings_before)
    emit(EventKind::kWarning, "dispenser warning: " + join(bit_names(raised)));
  if (warnings_before && !warnings_now)
    emit(EventKind::kWarningCleared, "dispenser warnings cleared");
  status_ = s;
}

void ModbusDispenser::refresh(DispenserStatusHandler done) {
  std::weak_ptr<bool> alive = alive_;
  read_status(bus_, options_.slave_id, clock(),
              [this, alive, done](std::error_code ec, const DispenserStatus& s) {
                if (alive.expired()) return;
                if (!ec && active_) apply_status(s);
                done(ec, s);
              });
}

void ModbusDispenser::write_command(std::uint16_t command, CompletionHandler done, bool urgent) {
  bus_.write(options_.slave_id, d::kCommand, {command}, std::move(done),
             {.retry = true, .urgent = urgent});
}

void ModbusDispenser::shot(const ShotRequest& request, ShotHandler done) {
  auto fail = [&](std::error_code ec) {
    boost::asio::post(io_, [done, ec, request] {
      ShotResult r;
      r.shot_id = request.shot_id;
      r.requested_ml = request.volume_ml;
      done(ec, r);
    });
  };
  const auto volume_raw = modbus::raw_from(spec(d::kShotVolumeUl), request.volume_ml, "mL");
  const auto flow_raw = modbus::raw_from(spec(d::kFlowRateUlPerS), request.flow_ml_per_s, "mL/s");
  const auto ratio_a_raw = modbus::to_raw(spec(d::kRatioA), request.ratio_a);
  const auto ratio_b_raw = modbus::to_raw(spec(d::kRatioB), request.ratio_b);
  if (request.shot_id == 0 || !modbus::in_range(spec(d::kShotVolumeUl), volume_raw) ||
      !modbus::in_range(spec(d::kFlowRateUlPerS), flow_raw) ||
      !modbus::in_range(spec(d::kRatioA), ratio_a_raw) ||
      !modbus::in_range(spec(d::kRatioB), ratio_b_raw)) {
    return fail(DriverError::kBadArgument);
  }
  if (!active_) return fail(DriverError::kNotConnected);
  if (shot_running_) return fail(DriverError::kBusy);
  shot_running_ = true;
  auto job = std::make_shared<ShotJob>();
  job->request = request;
  job->result.shot_id = request.shot_id;
  job->result.requested_ml = request.volume_ml;
  job->timer = std::make_unique<boost::asio::steady_timer>(io_);
  ++waits_running_;
  job->done = [this, done](std::error_code ec, const ShotResult& r) {
    shot_running_ = false;
    --waits_running_;
    done(ec, r);
  };
  std::weak_ptr<bool> alive = alive_;
  read_status(bus_, options_.slave_id, clock(),
              [this, alive, job](std::error_code ec, const DispenserStatus& s) {
                if (alive.expired()) return;
                if (ec) return job->done(ec, job->result);
                shot_checked(job, s);
              });
}

// The id and the reservoirs are checked before anything is written.
void ModbusDispenser::shot_checked(std::shared_ptr<ShotJob> job, const DispenserStatus& s) {
  const ShotRequest& request = job->request;
  ShotResult& result = job->result;
  result.device_last_shot_id = s.last_shot_id;
  result.device_state = s.state;
  if (request.shot_id < s.last_shot_id) {
    result.message = "shot id " + std::to_string(request.shot_id) +
                     " was already used on this dispenser: its last shot id is " +
                     std::to_string(s.last_shot_id) + " (use " +
                     std::to_string(s.last_shot_id + 1) + " or above)";
    return job->done(DriverError::kShotIdUsed, result);
  }
  const double share_a = request.ratio_a / (request.ratio_a + request.ratio_b);
  if (request.shot_id == s.last_shot_id) {
    // Poured before (e.g. by a previous run whose reply was lost): never again.
    result.already_executed = true;
    set_deadline(*job, request.volume_ml / request.flow_ml_per_s, options_.shot_time_margin_s);
    return job_wait(job);
  }
  const struct {
    ResinPart part;
    double have_ml, need_ml;
  } parts[] = {{ResinPart::kA, s.reservoir_a_ml, request.volume_ml * share_a},
               {ResinPart::kB, s.reservoir_b_ml, request.volume_ml * (1 - share_a)}};
  for (const auto& p : parts) {
    if (p.have_ml < p.need_ml) {
      result.message = std::string("not enough part ") + to_string(p.part) + ": " +
                       ml_text(p.have_ml) + " in the reservoir, shot " +
                       std::to_string(request.shot_id) + " needs " + ml_text(p.need_ml) +
                       " (refill it)";
      return job->done(DriverError::kNotEnoughResin, result);
    }
  }
  std::vector<std::uint16_t> words(d::kShotId + 2 - d::kRatioA);
  put(words, d::kRatioA, d::kRatioA, modbus::to_raw(spec(d::kRatioA), request.ratio_a));
  put(words, d::kRatioA, d::kRatioB, modbus::to_raw(spec(d::kRatioB), request.ratio_b));
  put(words, d::kRatioA, d::kShotVolumeUl,
      modbus::raw_from(spec(d::kShotVolumeUl), request.volume_ml, "mL"));
  put(words, d::kRatioA, d::kFlowRateUlPerS,
      modbus::raw_from(spec(d::kFlowRateUlPerS), request.flow_ml_per_s, "mL/s"));
  put(words, d::kRatioA, d::kShotId, request.shot_id);
  std::weak_ptr<bool> alive = alive_;
  bus_.write(options_.slave_id, d::kRatioA, words, [this, alive, job](std::error_code ec) {
    if (alive.expired()) return;
    if (ec) return job->done(ec, job->result);
    set_deadline(*job, options_.prime_time_s + job->request.volume_ml / job->request.flow_ml_per_s,
                 options_.shot_time_margin_s);
    job_start(job);
  });
}

// START or PURGE, written once: a lost reply is settled by reading back (job_readback), never
// by writing the command again blindly.
void ModbusDispenser::job_start(std::shared_ptr<ShotJob> job) {
  ++job->result.start_attempts;
  std::weak_ptr<bool> alive = alive_;
  bus_.write(options_.slave_id, d::kCommand,
             {job->is_purge ? d::kCommandPurge : d::kCommandStartShot},
             [=, this](std::error_code ec) {
               if (alive.expired()) return;
               if (!ec) return job_wait(job);
               if (ec == make_error_code(DriverError::kTimeout)) return job_readback(job);
               const std::error_code refusal = command_refusal(ec, DriverError::kDeviceAlarm);
               if (refusal == DriverError::kDeviceAlarm) {
                 job->result.message = "the dispenser refused to start: it is in alarm";
               }
               job->done(refusal, job->result);
             },
             {.retry = false});
}

// A lost START or PURGE reply: when the status shows the job started, wait for its end;
// otherwise write the command again, at most start_attempts times in all.
void ModbusDispenser::job_readback(std::shared_ptr<ShotJob> job) {
  ++job->result.readbacks;
  std::weak_ptr<bool> alive = alive_;
  read_status(bus_, options_.slave_id, clock(),
              [=, this](std::error_code ec, const DispenserStatus& s) {
                if (alive.expired()) return;
                if (ec == make_error_code(DriverError::kTimeout) && !past_deadline(*job))
                  return job_readback(job);
                if (ec) return job->done(ec, job->result);
                if (has_started(*job, s)) return job_wait(job);  // it started: never again
                if (job->result.start_attempts >= options_.start_attempts)
                  return job->done(DriverError::kTimeout, job->result);
                job_start(job);
              });
}

// A shot started when the device's last shot id reached it; a purge when the device purges,
// its totals grew, or it is in alarm (the wait reports the alarm).
bool ModbusDispenser::has_started(const ShotJob& job, const DispenserStatus& s) {
  if (!job.is_purge) return s.last_shot_id >= job.request.shot_id;
  return s.state == DispenserState::kPurging || s.state == DispenserState::kAlarm ||
         s.total_a_ml + s.total_b_ml > job.totals_before_ml;
}

void ModbusDispenser::wait_again(std::shared_ptr<ShotJob> job) {
  std::weak_ptr<bool> alive = alive_;
  job->timer->expires_after(seconds_duration(options_.poll_interval_s / 2));
  job->timer->async_wait([this, alive, job](boost::system::error_code tec) {
    if (tec || alive.expired()) return;
    job_wait(job);
  });
}

// "Wait for the end" of a shot or a purge: poll the status until the job's own check ends it
// (shot_progress, purge_progress); a read that times out is polled again; past the deadline the
// device is stopped (stop_after_timeout).
void ModbusDispenser::job_wait(std::shared_ptr<ShotJob> job) {
  std::weak_ptr<bool> alive = alive_;
  read_status(bus_, options_.slave_id, clock(),
              [=, this](std::error_code ec, const DispenserStatus& s) {
                if (alive.expired()) return;
                if (!ec) {
                  if (active_) apply_status(s);
                  if (job->is_purge ? purge_progress(job, s) : shot_progress(job, s)) return;
                } else if (ec != make_error_code(DriverError::kTimeout)) {
                  return job->done(ec, job->result);
                }
                if (past_deadline(*job)) return stop_after_timeout(job);
                wait_again(job);
              });
}

// True when the status ends the shot: idle after it, an alarm, or idle on another shot id.
bool ModbusDispenser::shot_progress(const std::shared_ptr<ShotJob>& job, const DispenserStatus& s) {
  job->result.device_last_shot_id = s.last_shot_id;
  job->result.device_state = s.state;
  const bool ours = s.last_shot_id == job->request.shot_id;
  if (ours) job->result.dispensed_ml = s.shot_dispensed_ml;
  if ((ours && s.state == DispenserState::kIdle) || s.state == DispenserState::kAlarm) {
    shot_ended(job, s);
    return true;
  }
  if (!ours && s.state == DispenserState::kIdle && !job->result.already_executed) {
    job->result.message = "shot " + std::to_string(job->request.shot_id) +
                          " was started but the dispenser's last shot id is " +
                          std::to_string(s.last_shot_id);
    job->done(DriverError::kProtocolError, job->result);
    return true;
  }
  return false;
}

// Idle after our shot: the whole volume, or less (stopped). Alarm: stopped by the device.
void ModbusDispenser::shot_ended(std::shared_ptr<ShotJob> job, const DispenserStatus& s) {
  ShotResult& r = job->result;
  const std::string id = "shot " + std::to_string(job->request.shot_id);
  if (s.state == DispenserState::kAlarm) {
    r.alarms = s.alarms;
    r.message = id + " stopped by the dispenser (" + join(s.alarms) + ") after " +
                ml_text(r.dispensed_ml) + " of " + ml_text(r.requested_ml);
    emit(EventKind::kAlarm, r.message);
    return job->done(DriverError::kDeviceAlarm, r);
  }
  const double missing_ml = r.requested_ml - r.dispensed_ml;
  if (missing_ml > std::max(0.001, options_.short_tolerance * r.requested_ml)) {
    r.message =
        id + " was stopped after " + ml_text(r.dispensed_ml) + " of " + ml_text(r.requested_ml);
    return job->done(DriverError::kShortShot, r);
  }
  job->done({}, r);
}

// A shot or purge past its time limit is stopped on the device, then reported with its state.
void ModbusDispenser::stop_after_timeout(std::shared_ptr<ShotJob> job) {
  std::weak_ptr<bool> alive = alive_;
  write_command(
      d::kCommandStop,
      [this, alive, job](std::error_code stop_ec) {
        if (alive.expired()) return;
        read_status(bus_, options_.slave_id, clock(),
                    [this, alive, job, stop_ec](std::error_code ec, const DispenserStatus& s) {
                      if (alive.expired()) return;
                      ShotResult& r = job->result;
                      if (!ec) {
                        r.device_state = s.state;
                        r.device_last_shot_id = s.last_shot_id;
                        if (!job->is_purge && s.last_shot_id == job->request.shot_id)
                          r.dispensed_ml = s.shot_dispensed_ml;
                      }
                      r.message =
                          std::string(job->is_purge ? "purge" : "shot ") +
                          (job->is_purge ? "" : std::to_string(job->request.shot_id)) +
                          " did not end in time; " +
                          (stop_ec ? "STOP failed: " + stop_ec.message() : std::string("stopped")) +
                          ", dispenser " + (ec ? "not answering" : to_string(s.state)) + " after " +
                          ml_text(r.dispensed_ml);
                      job->done(DriverError::kTimeout, r);
                    });
      },
      true);
}

void ModbusDispenser::purge(double volume_ml, CompletionHandler done) {
  const auto raw = modbus::raw_from(spec(d::kPurgeVolumeUl), volume_ml, "mL");
  if (!(volume_ml > 0) || !modbus::in_range(spec(d::kPurgeVolumeUl), raw)) {
    boost::asio::post(io_, [done] { done(DriverError::kBadArgument); });
    return;
  }
  if (!active_) {
    boost::asio::post(io_, [done] { done(DriverError::kNotConnected); });
    return;
  }
  auto job = std::make_shared<ShotJob>();
  job->is_purge = true;
  job->result.requested_ml = volume_ml;
  job->timer = std::make_unique<boost::asio::steady_timer>(io_);
  ++waits_running_;
  job->done = [this, done](std::error_code ec, const ShotResult&) {
    --waits_running_;
    done(ec);
  };
  std::weak_ptr<bool> alive = alive_;
  read_status(
      bus_, options_.slave_id, clock(), [=, this](std::error_code ec, const DispenserStatus& s) {
        if (alive.expired()) return;
        if (ec) return job->done(ec, job->result);
        job->totals_before_ml = s.total_a_ml + s.total_b_ml;
        std::vector<std::uint16_t> words(2);
        put(words, d::kPurgeVolumeUl, d::kPurgeVolumeUl, raw);
        bus_.write(options_.slave_id, d::kPurgeVolumeUl, words, [=, this](std::error_code ec2) {
          if (alive.expired()) return;
          if (ec2) return job->done(ec2, job->result);
          set_deadline(*job, options_.prime_time_s + volume_ml / options_.purge_flow_ml_per_s,
                       options_.shot_time_margin_s);
          job_start(job);
        });
      });
}

// True when the status ends the purge: idle or an alarm.
bool ModbusDispenser::purge_progress(const std::shared_ptr<ShotJob>& job,
                                     const DispenserStatus& s) {
  if (s.state == DispenserState::kPurging) job->seen_running = true;
  if (s.state != DispenserState::kAlarm && s.state != DispenserState::kIdle) return false;
  purge_ended(job, s);
  return true;
}

// The proof of a purge is in the totals: they grew by its volume.
void ModbusDispenser::purge_ended(std::shared_ptr<ShotJob> job, const DispenserStatus& s) {
  ShotResult& r = job->result;
  r.device_state = s.state;
  r.dispensed_ml = s.total_a_ml + s.total_b_ml - job->totals_before_ml;
  if (s.state == DispenserState::kAlarm) {
    r.alarms = s.alarms;
    return job->done(DriverError::kDeviceAlarm, r);
  }
  if (r.dispensed_ml <= 0 && !job->seen_running) return job->done(DriverError::kTimeout, r);
  const double missing_ml = r.requested_ml - r.dispensed_ml;
  if (missing_ml > std::max(0.001, options_.short_tolerance * r.requested_ml))
    return job->done(DriverError::kShortShot, r);
  job->done({}, r);
}

void ModbusDispenser::prime(double volume_ml, CompletionHandler done) {
  purge(volume_ml, std::move(done));
}

void ModbusDispenser::clear_alarms(CompletionHandler done) {
  std::weak_ptr<bool> alive = alive_;
  write_command(d::kCommandClearAlarm, [this, alive, done](std::error_code ec) {
    if (alive.expired()) return;
    ec = command_refusal(ec, DriverError::kDeviceAlarm);
    refresh([done, ec](std::error_code, const DispenserStatus&) { done(ec); });
  });
}

void ModbusDispenser::stop(CompletionHandler done) {
  write_command(d::kCommandStop, std::move(done), true);
}

void ModbusDispenser::refill(ResinPart part, double volume_ml, CompletionHandler done) {
  const auto raw = modbus::raw_from(spec(d::kRefillVolumeUl), volume_ml, "mL");
  if (!(volume_ml > 0) || !modbus::in_range(spec(d::kRefillVolumeUl), raw)) {
    boost::asio::post(io_, [done] { done(DriverError::kBadArgument); });
    return;
  }
  std::vector<std::uint16_t> words(2);
  put(words, d::kRefillVolumeUl, d::kRefillVolumeUl, raw);
  const std::uint16_t command = part == ResinPart::kA ? d::kCommandRefillA : d::kCommandRefillB;
  std::weak_ptr<bool> alive = alive_;
  bus_.write(options_.slave_id, d::kRefillVolumeUl, words,
             [this, alive, command, done](std::error_code ec) {
               if (alive.expired()) return;
               if (ec) return done(ec);
               // Not retried: a refill counted twice would overstate the level.
               bus_.write(
                   options_.slave_id, d::kCommand, {command},
                   [this, alive, done](std::error_code ec2) {
                     if (alive.expired()) return;
                     // kBadArgument: it would overflow the reservoir.
                     ec2 = command_refusal(ec2, DriverError::kRejected);
                     refresh([done, ec2](std::error_code, const DispenserStatus&) { done(ec2); });
                   },
                   {.retry = false});
             });
}

}  // namespace flexcast::drivers
