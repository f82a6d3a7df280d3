#include "drivers/tilt/modbus_tilt_table.h"

#include <boost/asio/post.hpp>
#include <chrono>
#include <cmath>
#include <numbers>

#include "firmware_protocols/modbus/tilt_registers.h"

namespace flexcast::drivers {
namespace {

namespace t = modbus::tilt;
using Clock = std::chrono::steady_clock;

constexpr std::uint16_t kBlockCount = t::kRockCyclesDone + 1;  // registers 0..9 in one read
constexpr double kMaxSpeedDegPerS = 90;                        // speed_cdeg_per_s max 9000

TiltState to_state(std::uint16_t raw) {
  switch (static_cast<t::State>(raw)) {
    case t::State::kIdle:
      return TiltState::kIdle;
    case t::State::kHoming:
      return TiltState::kHoming;
    case t::State::kMoving:
      return TiltState::kMoving;
    case t::State::kRocking:
      return TiltState::kRocking;
    case t::State::kFault:
      return TiltState::kFault;
    case t::State::kEstopped:
      return TiltState::kEstopped;
  }
  return TiltState::kFault;
}

bool in_motion(TiltState s) {
  return s == TiltState::kHoming || s == TiltState::kMoving || s == TiltState::kRocking;
}

const modbus::RegisterSpec& spec(std::uint16_t address) {
  return *modbus::find_register(modbus::RegisterTable(t::kRegisters), address);
}

// The value of the register at `address` of a block read from 0, in `unit`, by its RegisterSpec.
double value_at(const std::vector<std::uint16_t>& w, std::uint16_t address, std::string_view unit) {
  const modbus::RegisterSpec& s = spec(address);
  return modbus::value_in(s, modbus::decode(s.type, &w[address]), unit);
}

void read_status(ModbusBus& bus, int slave, const DeviceClock& clock, TiltStatusHandler done,
                 ModbusRequestOptions request = {}) {
  bus.read(
      slave, 0, kBlockCount,
      [done, &clock](std::error_code ec, std::vector<std::uint16_t> w) {
        if (ec) return done(ec, {});
        TiltStatus s;
        s.state = to_state(w[t::kState]);
        s.homed = w[t::kFlags] & t::kFlagHomed;
        s.angle_deg = value_at(w, t::kAngleCdeg, "deg");
        s.velocity_deg_per_s = value_at(w, t::kVelocityCdegPerS, "deg/s");
        s.fault_code = w[t::kFaultCode];
        s.move_counter = static_cast<std::uint32_t>(
            modbus::decode(spec(t::kMoveCounter).type, &w[t::kMoveCounter]));
        s.rock_cycles_done = w[t::kRockCyclesDone];
        s.time = clock.now();
        done({}, s);
      },
      request);
}

}  // namespace

const char* to_string(TiltState state) {
  switch (state) {
    case TiltState::kOffline:
      return "offline";
    case TiltState::kIdle:
      return "idle";
    case TiltState::kHoming:
      return "homing";
    case TiltState::kMoving:
      return "moving";
    case TiltState::kRocking:
      return "rocking";
    case TiltState::kFault:
      return "fault";
    case TiltState::kEstopped:
      return "estopped";
  }
  return "unknown";
}

struct ModbusTiltTable::Motion {
  std::uint16_t command = 0;
  std::uint32_t counter_before = 0;
  int attempts = 0;
  Clock::time_point deadline;     // device time: the motion should be over
  Clock::time_point slack_until;  // steady time: at least the margin has passed
  CompletionHandler done;
  boost::asio::steady_timer timer;
  explicit Motion(boost::asio::io_context& io) : timer(io) {}
};

const DeviceClock& ModbusTiltTable::clock() const {
  return options_.clock ? *options_.clock : DeviceClock::steady();
}

bool ModbusTiltTable::past_deadline(const Motion& motion) const {
  return clock().now() > motion.deadline && Clock::now() > motion.slack_until;
}

ModbusTiltTable::ModbusTiltTable(boost::asio::io_context& io, ModbusBus& bus,
                                 const ModbusTiltTableOptions& options)
    : io_(io), bus_(bus), options_(options), poll_timer_(io) {}

ModbusTiltTable::~ModbusTiltTable() {
  *alive_ = false;
  poll_timer_.cancel();
}

ReturnType ModbusTiltTable::configure() {
  if (options_.slave_id < modbus::kMinUnitId || options_.slave_id > modbus::kMaxUnitId ||
      !(options_.poll_interval_s > 0) || !(options_.speed_deg_per_s > 0) ||
      options_.speed_deg_per_s > kMaxSpeedDegPerS || !(options_.accel_deg_per_s2 > 0) ||
      options_.accel_deg_per_s2 > 360 || options_.command_attempts < 1) {
    return ReturnType::kBadArgument;
  }
  return ReturnType::kOk;
}

// Posted, never called inline: the handler sees the state the event reports.
void ModbusTiltTable::emit(EventKind kind, std::string message) {
  if (!on_event_) return;
  std::weak_ptr<bool> alive = alive_;
  boost::asio::post(
      io_, [this, alive, event = DeviceEvent{"tilt", kind, std::move(message), clock().now()}] {
        if (!alive.expired() && on_event_) on_event_(event);
      });
}

void ModbusTiltTable::activate(CompletionHandler done) {
  if (configure() != ReturnType::kOk) {
    boost::asio::post(io_, [done] { done(DriverError::kBadArgument); });
    return;
  }
  std::weak_ptr<bool> alive = alive_;
  bus_.read(options_.slave_id, t::kDeviceType, 2,
            [this, alive, done](std::error_code ec, std::vector<std::uint16_t> w) {
              if (alive.expired()) return;
              if (ec) return done(ec);
              if (w[0] != t::kDeviceTypeValue) return done(DriverError::kWrongDevice);
              read_status(bus_, options_.slave_id, clock(),
                          [this, alive, done](std::error_code ec2, const TiltStatus& s) {
                            if (alive.expired()) return;
                            if (ec2) return done(ec2);
                            active_ = true;
                            offline_reported_ = false;
                            apply_status(s);
                            emit(EventKind::kConnected,
                                 "tilt table " + std::to_string(options_.slave_id) + " on " +
                                     bus_.endpoint().to_string() + " ready");
                            schedule_poll();
                            done({});
                          });
            });
}

void ModbusTiltTable::deactivate() {
  active_ = false;
  poll_timer_.cancel();
  status_.state = TiltState::kOffline;
}

void ModbusTiltTable::schedule_poll() {
  std::weak_ptr<bool> alive = alive_;
  poll_timer_.expires_after(seconds_duration(options_.poll_interval_s));
  poll_timer_.async_wait([this, alive](boost::system::error_code ec) {
    if (ec || alive.expired() || !active_) return;
    // A motion being waited on reads the status twice as often: no keep-alive poll beside it.
    if (poll_in_flight_ || motion_running_) return schedule_poll();
    poll_in_flight_ = true;
    read_status(bus_, options_.slave_id, clock(),
                [this, alive](std::error_code rec, const TiltStatus& s) {
                  if (alive.expired()) return;
                  poll_in_flight_ = false;
                  if (!active_) return;
                  if (rec) {
                    if (!offline_reported_) {
                      offline_reported_ = true;
                      status_.state = TiltState::kOffline;
                      emit(EventKind::kLinkLost, "tilt table not answering: " + rec.message());
                    }
                  } else {
                    if (offline_reported_) {
                      offline_reported_ = false;
                      emit(EventKind::kReconnected, "tilt table answering again");
                    }
                    apply_status(s);
                  }
                  schedule_poll();
                },
                {.retry = true, .background = true});
  });
}

void ModbusTiltTable::apply_status(const TiltStatus& s) {
  if (s.state == TiltState::kFault && status_.state != TiltState::kFault) {
    emit(EventKind::kFault, "tilt table drive fault (code " + std::to_string(s.fault_code) +
                                ") at " + std::to_string(s.angle_deg) + " deg");
  }
  status_ = s;
}

void ModbusTiltTable::refresh(TiltStatusHandler done) {
  std::weak_ptr<bool> alive = alive_;
  read_status(bus_, options_.slave_id, clock(),
              [this, alive, done](std::error_code ec, const TiltStatus& s) {
                if (alive.expired()) return;
                if (!ec && active_) apply_status(s);
                done(ec, s);
              });
}

void ModbusTiltTable::home(CompletionHandler done) {
  run_motion(t::kCommandHome, {}, 45.0 / 10.0, std::move(done));
}

void ModbusTiltTable::move_to(double angle_deg, CompletionHandler done) {
  const auto target = modbus::to_raw(spec(t::kTargetCdeg), angle_deg);
  if (!modbus::in_range(spec(t::kTargetCdeg), target)) {
    boost::asio::post(io_, [done] { done(DriverError::kBadArgument); });
    return;
  }
  const double distance = std::abs(angle_deg - status_.angle_deg);
  run_motion(
      t::kCommandMove,
      {{t::kTargetCdeg, target},
       {t::kSpeedCdegPerS, modbus::to_raw(spec(t::kSpeedCdegPerS), options_.speed_deg_per_s)},
       {t::kAccelCdegPerS2, modbus::to_raw(spec(t::kAccelCdegPerS2), options_.accel_deg_per_s2)}},
      distance / options_.speed_deg_per_s + options_.speed_deg_per_s / options_.accel_deg_per_s2,
      std::move(done));
}

void ModbusTiltTable::rock(const RockProgram& program, CompletionHandler done) {
  const auto amplitude = modbus::to_raw(spec(t::kRockAmplitudeCdeg), program.amplitude_deg);
  const auto period = modbus::raw_from(spec(t::kRockPeriodMs), program.period_s, "s");
  const auto cycles = static_cast<std::int64_t>(program.cycles);
  // The table refuses a program whose peak speed exceeds its speed limit: raise the limit.
  const double peak_deg_per_s = program.amplitude_deg * 2 * std::numbers::pi / program.period_s;
  const double step = spec(t::kSpeedCdegPerS).scale;  // the speed limit's resolution, deg/s
  const double speed = std::max(options_.speed_deg_per_s, std::ceil(peak_deg_per_s / step) * step);
  if (!modbus::in_range(spec(t::kRockAmplitudeCdeg), amplitude) ||
      !modbus::in_range(spec(t::kRockPeriodMs), period) ||
      !modbus::in_range(spec(t::kRockCycles), cycles) || !(program.period_s > 0) ||
      speed > kMaxSpeedDegPerS) {
    boost::asio::post(io_, [done] { done(DriverError::kBadArgument); });
    return;
  }
  run_motion(
      t::kCommandRock,
      {{t::kSpeedCdegPerS, modbus::to_raw(spec(t::kSpeedCdegPerS), speed)},
       {t::kAccelCdegPerS2, modbus::to_raw(spec(t::kAccelCdegPerS2), options_.accel_deg_per_s2)},
       {t::kRockAmplitudeCdeg, amplitude},
       {t::kRockPeriodMs, period},
       {t::kRockCycles, cycles}},
      program.period_s * program.cycles, std::move(done));
}

void ModbusTiltTable::run_motion(std::uint16_t command,
                                 std::vector<std::pair<std::uint16_t, std::int64_t>> set_points,
                                 double expected_s, CompletionHandler done) {
  if (!active_) {
    boost::asio::post(io_, [done] { done(DriverError::kNotConnected); });
    return;
  }
  if (motion_running_) {
    boost::asio::post(io_, [done] { done(DriverError::kBusy); });
    return;
  }
  motion_running_ = true;
  auto motion = std::make_shared<Motion>(io_);
  motion->command = command;
  motion->deadline = clock().now() + seconds_duration(expected_s + options_.motion_time_margin_s);
  motion->slack_until = Clock::now() + seconds_duration(options_.motion_time_margin_s);
  motion->done = [this, done](std::error_code ec) {
    motion_running_ = false;
    done(ec);
  };
  std::weak_ptr<bool> alive = alive_;
  read_status(bus_, options_.slave_id, clock(),
              [=, this, points = std::move(set_points)](std::error_code ec, const TiltStatus& s) {
                if (alive.expired()) return;
                if (ec) return motion->done(ec);
                motion->counter_before = s.move_counter;
                if (points.empty()) return send_command(motion);
                // Set points are contiguous holding registers from the first one given.
                const std::uint16_t first = points.front().first;
                const std::uint16_t last = points.back().first;
                std::vector<std::uint16_t> words(last - first + 1);
                for (const auto& [address, raw] : points)
                  modbus::encode(spec(address).type, raw, &words[address - first]);
                bus_.write(options_.slave_id, first, words, [=, this](std::error_code wec) {
                  if (alive.expired()) return;
                  if (wec) return motion->done(command_refusal(wec, DriverError::kRejected));
                  send_command(motion);
                });
              });
}

void ModbusTiltTable::send_command(std::shared_ptr<Motion> motion) {
  ++motion->attempts;
  std::weak_ptr<bool> alive = alive_;
  bus_.write(options_.slave_id, t::kCommand, {motion->command},
             [=, this](std::error_code ec) {
               if (alive.expired()) return;
               if (!ec) return wait(motion);
               if (ec == make_error_code(DriverError::kTimeout)) return readback(motion);
               motion->done(command_refusal(ec, DriverError::kRejected));
             },
             {.retry = false});
}

void ModbusTiltTable::readback(std::shared_ptr<Motion> motion) {
  std::weak_ptr<bool> alive = alive_;
  read_status(bus_, options_.slave_id, clock(), [=, this](std::error_code ec, const TiltStatus& s) {
    if (alive.expired()) return;
    if (ec == make_error_code(DriverError::kTimeout) && !past_deadline(*motion))
      return readback(motion);
    if (ec) return motion->done(ec);
    if (in_motion(s.state) || s.move_counter != motion->counter_before ||
        s.state == TiltState::kFault) {
      return wait(motion);  // the command was taken
    }
    if (motion->attempts >= options_.command_attempts) return motion->done(DriverError::kTimeout);
    send_command(motion);
  });
}

void ModbusTiltTable::wait(std::shared_ptr<Motion> motion) {
  std::weak_ptr<bool> alive = alive_;
  read_status(bus_, options_.slave_id, clock(), [=, this](std::error_code ec, const TiltStatus& s) {
    if (alive.expired()) return;
    if (!ec) {
      if (active_) apply_status(s);
      if (s.state == TiltState::kIdle)
        return motion->done(s.move_counter != motion->counter_before
                                ? std::error_code()
                                : make_error_code(DriverError::kAborted));
      if (s.state == TiltState::kFault) return motion->done(DriverError::kDeviceAlarm);
      if (s.state == TiltState::kEstopped) return motion->done(DriverError::kAborted);
    } else if (ec != make_error_code(DriverError::kTimeout)) {
      return motion->done(ec);
    }
    if (past_deadline(*motion)) return stop_after_timeout(motion);
    motion->timer.expires_after(seconds_duration(options_.poll_interval_s / 2));
    motion->timer.async_wait([=, this](boost::system::error_code tec) {
      if (tec || alive.expired()) return;
      wait(motion);
    });
  });
}

// A motion past its time limit is stopped on the table; the event names the state it was left in.
void ModbusTiltTable::stop_after_timeout(std::shared_ptr<Motion> motion) {
  std::weak_ptr<bool> alive = alive_;
  stop([this, alive, motion](std::error_code stop_ec) {
    if (alive.expired()) return;
    read_status(bus_, options_.slave_id, clock(),
                [this, alive, motion, stop_ec](std::error_code ec, const TiltStatus& s) {
                  if (alive.expired()) return;
                  if (!ec && active_) apply_status(s);
                  emit(EventKind::kFault,
                       std::string("tilt motion did not end in time; ") +
                           (stop_ec ? "stop failed: " + stop_ec.message() : "stopped") +
                           ", table " + (ec ? "not answering" : to_string(s.state)));
                  motion->done(DriverError::kTimeout);
                });
  });
}

void ModbusTiltTable::stop(CompletionHandler done) {
  bus_.write(options_.slave_id, t::kCommand, {t::kCommandStop}, std::move(done),
             {.retry = true, .urgent = true});
}

// An acknowledged E-STOP is latched on the table (un-homed): read() says so at once, before
// the next poll, so whoever acts on the completion sees the state it reports.
void ModbusTiltTable::emergency_stop(CompletionHandler done) {
  std::weak_ptr<bool> alive = alive_;
  bus_.write(options_.slave_id, t::kCommand, {t::kCommandEstop},
             [this, alive, done](std::error_code ec) {
               if (!ec && !alive.expired() && active_) {
                 status_.state = TiltState::kEstopped;
                 status_.homed = false;
                 status_.time = clock().now();
               }
               if (done) done(ec);
             },
             {.retry = true, .urgent = true});
}

void ModbusTiltTable::clear(CompletionHandler done) {
  std::weak_ptr<bool> alive = alive_;
  bus_.write(options_.slave_id, t::kCommand, {t::kCommandClear},
             [this, alive, done](std::error_code ec) {
               if (alive.expired()) return;
               refresh([done, ec](std::error_code, const TiltStatus&) { done(ec); });
             });
}

}  // namespace flexcast::drivers
