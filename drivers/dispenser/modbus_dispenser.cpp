#include "dispenser/modbus_dispenser.h"

#include <boost/asio/post.hpp>
#include <chrono>
#include <cmath>

#include "modbus/dispenser_registers.h"

namespace flexcast::drivers {
namespace {

namespace d = modbus::dispenser;
using Clock = std::chrono::steady_clock;

// Registers polled in one read (0..16) and the running shot's volume (18..19).
constexpr std::uint16_t kBlockCount = d::kPressureCbar + 1;
constexpr std::uint16_t kShotBlockCount = 2;

std::uint32_t u32_at(const std::vector<std::uint16_t>& words, std::uint16_t address,
                     std::uint16_t base = 0) {
  return static_cast<std::uint32_t>(
      modbus::decode(modbus::RegisterType::kU32, &words[address - base]));
}

std::vector<std::string> alarm_names(std::uint16_t bits) {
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

// Reads the whole state in two transactions.
void read_status(ModbusBus& bus, int slave, DispenserStatusHandler done) {
  bus.read(slave, 0, kBlockCount,
           [&bus, slave, done](std::error_code ec, std::vector<std::uint16_t> w) {
             if (ec) return done(ec, {});
             DispenserStatus s;
             s.state = to_state(w[d::kState]);
             s.alarm_bits = w[d::kAlarms];
             s.alarms = alarm_names(s.alarm_bits);
             s.last_shot_id = u32_at(w, d::kLastShotId);
             s.shot_counter = u32_at(w, d::kShotCounter);
             s.total_a_ml = u32_at(w, d::kTotalAUl) / 1000.0;
             s.total_b_ml = u32_at(w, d::kTotalBUl) / 1000.0;
             s.reservoir_a_ml = u32_at(w, d::kReservoirAUl) / 1000.0;
             s.reservoir_b_ml = u32_at(w, d::kReservoirBUl) / 1000.0;
             s.pressure_bar = w[d::kPressureCbar] / 100.0;
             bus.read(slave, d::kShotDispensedUl, kShotBlockCount,
                      [done, s](std::error_code ec2, std::vector<std::uint16_t> w2) mutable {
                        if (ec2) return done(ec2, {});
                        s.shot_dispensed_ml =
                            u32_at(w2, d::kShotDispensedUl, d::kShotDispensedUl) / 1000.0;
                        done({}, s);
                      });
           });
}

const modbus::RegisterSpec& spec(std::uint16_t address) {
  return *modbus::find_register(modbus::RegisterTable(d::kRegisters), address);
}

void put(std::vector<std::uint16_t>& words, std::uint16_t base, std::uint16_t address,
         std::int64_t raw) {
  const modbus::RegisterSpec& s = spec(address);
  modbus::encode(s.type, raw, &words[address - base]);
}

std::chrono::steady_clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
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
  Clock::time_point deadline;
  bool seen_running = false;
  std::unique_ptr<boost::asio::steady_timer> timer;
};

ModbusDispenser::ModbusDispenser(boost::asio::io_context& io, ModbusBus& bus,
                                 const ModbusDispenserOptions& options)
    : io_(io), bus_(bus), options_(options), poll_timer_(io) {}

ModbusDispenser::~ModbusDispenser() {
  *alive_ = false;
  poll_timer_.cancel();
}

ReturnType ModbusDispenser::configure() {
  if (options_.slave_id < 1 || options_.slave_id > 247 || !(options_.poll_interval_s > 0) ||
      options_.watchdog_ms < 0 || options_.watchdog_ms > 60000 || options_.start_attempts < 1) {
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
  boost::asio::post(io_, [this, alive,
                          event = DeviceEvent{"dispenser", kind, std::move(message), Clock::now()}] {
    if (!alive.expired() && on_event_) on_event_(event);
  });
}

void ModbusDispenser::activate(CompletionHandler done) {
  if (configure() != ReturnType::kOk) {
    boost::asio::post(io_, [done] { done(DriverError::kBadArgument); });
    return;
  }
  std::weak_ptr<bool> alive = alive_;
  const int slave = options_.slave_id;
  bus_.read(
      slave, d::kDeviceType, 2,
      [this, alive, done, slave](std::error_code ec, std::vector<std::uint16_t> w) {
        if (alive.expired()) return;
        if (ec) return done(ec);
        if (w[0] != d::kDeviceTypeValue) return done(DriverError::kWrongDevice);
        const std::uint16_t watchdog = static_cast<std::uint16_t>(options_.watchdog_ms);
        bus_.write(slave, d::kWatchdogMs, {watchdog}, [this, alive, done](std::error_code ec2) {
          if (alive.expired()) return;
          if (ec2) return done(ec2);
          read_status(bus_, options_.slave_id,
                      [this, alive, done](std::error_code ec3, const DispenserStatus& s) {
                        if (alive.expired()) return;
                        if (ec3) return done(ec3);
                        active_ = true;
                        offline_reported_ = false;
                        apply_status(s);
                        emit(EventKind::kConnected, "dispenser " +
                                                        std::to_string(options_.slave_id) + " on " +
                                                        bus_.endpoint().to_string() + " ready");
                        schedule_poll();
                        done({});
                      });
        });
      });
}

void ModbusDispenser::deactivate() {
  if (!active_) return;
  active_ = false;
  poll_timer_.cancel();
  bus_.write(options_.slave_id, d::kWatchdogMs, {0}, [](std::error_code) {});
  status_.state = DispenserState::kOffline;
}

void ModbusDispenser::schedule_poll() {
  std::weak_ptr<bool> alive = alive_;
  poll_timer_.expires_after(seconds(options_.poll_interval_s));
  poll_timer_.async_wait([this, alive](boost::system::error_code ec) {
    if (ec || alive.expired() || !active_) return;
    poll();
  });
}

void ModbusDispenser::poll() {
  if (poll_in_flight_) return schedule_poll();
  poll_in_flight_ = true;
  std::weak_ptr<bool> alive = alive_;
  read_status(bus_, options_.slave_id, [this, alive](std::error_code ec, const DispenserStatus& s) {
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
                   {static_cast<std::uint16_t>(options_.watchdog_ms)}, [](std::error_code) {});
        emit(EventKind::kReconnected, "dispenser answering again");
      }
      apply_status(s);
    }
    schedule_poll();
  });
}

void ModbusDispenser::apply_status(const DispenserStatus& s) {
  const std::uint16_t raised = s.alarm_bits & ~status_.alarm_bits;
  if (raised) emit(EventKind::kAlarm, "dispenser alarm: " + join(alarm_names(raised)));
  if (status_.alarm_bits && !s.alarm_bits)
    emit(EventKind::kAlarmCleared, "dispenser alarms cleared");
  status_ = s;
}

void ModbusDispenser::refresh(DispenserStatusHandler done) {
  std::weak_ptr<bool> alive = alive_;
  read_status(bus_, options_.slave_id,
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
    boost::asio::post(io_, [done, ec, id = request.shot_id] {
      ShotResult r;
      r.shot_id = id;
      done(ec, r);
    });
  };
  const auto volume_raw = modbus::to_raw(spec(d::kShotVolumeUl), request.volume_ml * 1000.0);
  const auto flow_raw = modbus::to_raw(spec(d::kFlowRateUlPerS), request.flow_ml_per_s * 1000.0);
  const auto ratio_a_raw = std::llround(request.ratio_a * 100);
  const auto ratio_b_raw = std::llround(request.ratio_b * 100);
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
  job->timer = std::make_unique<boost::asio::steady_timer>(io_);
  job->done = [this, done](std::error_code ec, const ShotResult& r) {
    shot_running_ = false;
    done(ec, r);
  };
  std::weak_ptr<bool> alive = alive_;
  const int slave = options_.slave_id;
  bus_.read(slave, d::kLastShotId, 2, [=, this](std::error_code ec, std::vector<std::uint16_t> w) {
    if (alive.expired()) return;
    if (ec) return job->done(ec, job->result);
    const std::uint32_t last = u32_at(w, d::kLastShotId, d::kLastShotId);
    if (request.shot_id < last) return job->done(DriverError::kBadArgument, job->result);
    if (request.shot_id == last) {
      // Poured before (e.g. by a previous run whose reply was lost): never again.
      job->result.already_executed = true;
      job->deadline = Clock::now() + seconds(options_.shot_time_margin_s +
                                             request.volume_ml / request.flow_ml_per_s);
      return shot_wait(job);
    }
    std::vector<std::uint16_t> words(d::kShotId + 2 - d::kRatioA);
    put(words, d::kRatioA, d::kRatioA, ratio_a_raw);
    put(words, d::kRatioA, d::kRatioB, ratio_b_raw);
    put(words, d::kRatioA, d::kShotVolumeUl, volume_raw);
    put(words, d::kRatioA, d::kFlowRateUlPerS, flow_raw);
    put(words, d::kRatioA, d::kShotId, request.shot_id);
    bus_.write(slave, d::kRatioA, words, [=, this](std::error_code ec2) {
      if (alive.expired()) return;
      if (ec2) return job->done(ec2, job->result);
      job->deadline = Clock::now() + seconds(options_.prime_time_s + options_.shot_time_margin_s +
                                             request.volume_ml / request.flow_ml_per_s);
      shot_start(job);
    });
  });
}

void ModbusDispenser::shot_start(std::shared_ptr<ShotJob> job) {
  ++job->result.start_attempts;
  std::weak_ptr<bool> alive = alive_;
  bus_.write(options_.slave_id, d::kCommand, {d::kCommandStartShot},
             [=, this](std::error_code ec) {
               if (alive.expired()) return;
               if (!ec) return job->is_purge ? operation_wait(job) : shot_wait(job);
               if (ec == make_error_code(DriverError::kTimeout)) return shot_readback(job);
               if (ec == make_error_code(modbus::ExceptionCode::kServerDeviceBusy))
                 return job->done(DriverError::kBusy, job->result);
               if (ec == make_error_code(modbus::ExceptionCode::kServerDeviceFailure)) {
                 return job->done(DriverError::kDeviceAlarm, job->result);
               }
               job->done(ec, job->result);
             },
             {.retry = false});
}

void ModbusDispenser::shot_readback(std::shared_ptr<ShotJob> job) {
  ++job->result.readbacks;
  std::weak_ptr<bool> alive = alive_;
  read_status(bus_, options_.slave_id, [=, this](std::error_code ec, const DispenserStatus& s) {
    if (alive.expired()) return;
    if (ec == make_error_code(DriverError::kTimeout) && Clock::now() < job->deadline)
      return shot_readback(job);
    if (ec) return job->done(ec, job->result);
    if (s.last_shot_id >= job->request.shot_id) return shot_wait(job);  // it started: never again
    if (job->result.start_attempts >= options_.start_attempts) {
      return job->done(DriverError::kTimeout, job->result);
    }
    shot_start(job);
  });
}

void ModbusDispenser::shot_wait(std::shared_ptr<ShotJob> job) {
  std::weak_ptr<bool> alive = alive_;
  read_status(bus_, options_.slave_id, [=, this](std::error_code ec, const DispenserStatus& s) {
    if (alive.expired()) return;
    if (!ec) {
      if (active_) apply_status(s);
      job->result.dispensed_ml = s.shot_dispensed_ml;
      const bool ours = s.last_shot_id == job->request.shot_id;
      if (ours && s.state == DispenserState::kIdle) return job->done({}, job->result);
      if (s.state == DispenserState::kAlarm) {
        emit(EventKind::kAlarm,
             "shot " + std::to_string(job->request.shot_id) + " stopped: " + join(s.alarms));
        return job->done(DriverError::kDeviceAlarm, job->result);
      }
      if (!ours && s.state == DispenserState::kIdle && !job->result.already_executed) {
        return job->done(DriverError::kProtocolError,
                         job->result);  // started yet not the last shot
      }
    } else if (ec != make_error_code(DriverError::kTimeout)) {
      return job->done(ec, job->result);
    }
    if (Clock::now() > job->deadline) return job->done(DriverError::kTimeout, job->result);
    job->timer->expires_after(seconds(options_.poll_interval_s / 2));
    job->timer->async_wait([=, this](boost::system::error_code tec) {
      if (tec || alive.expired()) return;
      shot_wait(job);
    });
  });
}

void ModbusDispenser::operation_wait(std::shared_ptr<ShotJob> job) {
  std::weak_ptr<bool> alive = alive_;
  read_status(bus_, options_.slave_id, [=, this](std::error_code ec, const DispenserStatus& s) {
    if (alive.expired()) return;
    if (!ec) {
      if (active_) apply_status(s);
      if (s.state == DispenserState::kPurging) job->seen_running = true;
      if (s.state == DispenserState::kAlarm)
        return job->done(DriverError::kDeviceAlarm, job->result);
      if (s.state == DispenserState::kIdle) return job->done({}, job->result);
    } else if (ec != make_error_code(DriverError::kTimeout)) {
      return job->done(ec, job->result);
    }
    if (Clock::now() > job->deadline) return job->done(DriverError::kTimeout, job->result);
    job->timer->expires_after(seconds(options_.poll_interval_s / 2));
    job->timer->async_wait([=, this](boost::system::error_code tec) {
      if (tec || alive.expired()) return;
      operation_wait(job);
    });
  });
}

void ModbusDispenser::purge(double volume_ml, CompletionHandler done) {
  const auto raw = modbus::to_raw(spec(d::kPurgeVolumeUl), volume_ml * 1000.0);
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
  job->timer = std::make_unique<boost::asio::steady_timer>(io_);
  job->done = [done](std::error_code ec, const ShotResult&) { done(ec); };
  std::vector<std::uint16_t> words(2);
  put(words, d::kPurgeVolumeUl, d::kPurgeVolumeUl, raw);
  std::weak_ptr<bool> alive = alive_;
  bus_.write(options_.slave_id, d::kPurgeVolumeUl, words, [=, this](std::error_code ec) {
    if (alive.expired()) return;
    if (ec) return job->done(ec, job->result);
    // Purge time at the set flow rate is unknown here; allow for a flow of at least 1 mL/s.
    job->deadline = Clock::now() +
                    seconds(options_.shot_time_margin_s + options_.prime_time_s + volume_ml / 1.0);
    // A lost reply to PURGE is not retried: purging twice only wastes resin, but never
    // silently; the wait below reports what the device did.
    bus_.write(options_.slave_id, d::kCommand, {d::kCommandPurge},
               [=, this](std::error_code ec2) {
                 if (alive.expired()) return;
                 if (ec2 && ec2 != make_error_code(DriverError::kTimeout)) {
                   if (ec2 == make_error_code(modbus::ExceptionCode::kServerDeviceFailure)) {
                     return job->done(DriverError::kDeviceAlarm, job->result);
                   }
                   if (ec2 == make_error_code(modbus::ExceptionCode::kServerDeviceBusy)) {
                     return job->done(DriverError::kBusy, job->result);
                   }
                   return job->done(ec2, job->result);
                 }
                 operation_wait(job);
               },
               {.retry = false});
  });
}

void ModbusDispenser::prime(double volume_ml, CompletionHandler done) {
  purge(volume_ml, std::move(done));
}

void ModbusDispenser::clear_alarms(CompletionHandler done) {
  std::weak_ptr<bool> alive = alive_;
  write_command(d::kCommandClearAlarm, [this, alive, done](std::error_code ec) {
    if (alive.expired()) return;
    if (ec == make_error_code(modbus::ExceptionCode::kServerDeviceFailure))
      ec = DriverError::kDeviceAlarm;
    refresh([done, ec](std::error_code, const DispenserStatus&) { done(ec); });
  });
}

void ModbusDispenser::stop(CompletionHandler done) {
  write_command(d::kCommandStop, std::move(done), true);
}

}  // namespace flexcast::drivers
