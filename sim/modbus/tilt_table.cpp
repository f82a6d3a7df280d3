#include "sim/modbus/tilt_table.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace flexcast::sim {
namespace t = modbus::tilt;
using modbus::ExceptionCode;

namespace {

const modbus::RegisterSpec& spec(std::uint16_t address) {
  return *modbus::find_register(t::kRegisters, address);
}

// A register's engineering value (deg, deg/s) as a raw value, held in its [min_raw, max_raw].
std::int64_t raw_clamped(std::uint16_t address, double value) {
  const modbus::RegisterSpec& s = spec(address);
  return std::clamp(modbus::to_raw(s, value), s.min_raw, s.max_raw);
}

// A set point's raw value in its engineering unit (deg, deg/s, deg/s²).
double value_of(std::uint16_t address, std::int64_t raw) {
  return modbus::to_value(spec(address), raw);
}

constexpr SimTicks kSimTicksPerMs = kSimTicksPerS / 1000;

// Trapezoidal (or triangular) profile over `distance` ≥ 0: position and velocity at time s.
struct Trapezoid {
  double distance, speed, accel;
  double ramp_s() const { return std::min(speed / accel, std::sqrt(distance / accel)); }
  double peak() const { return accel * ramp_s(); }
  double duration() const {
    const double ramp = ramp_s();
    const double cruise = (distance - accel * ramp * ramp) / peak();
    return 2 * ramp + std::max(0.0, cruise);
  }
  double position(double s) const {
    const double ramp = ramp_s(), total = duration();
    if (s <= 0) return 0;
    if (s >= total) return distance;
    if (s < ramp) return 0.5 * accel * s * s;
    if (s > total - ramp) {
      const double left = total - s;
      return distance - 0.5 * accel * left * left;
    }
    return 0.5 * accel * ramp * ramp + peak() * (s - ramp);
  }
  double velocity(double s) const {
    const double ramp = ramp_s(), total = duration();
    if (s <= 0 || s >= total) return 0;
    if (s < ramp) return accel * s;
    if (s > total - ramp) return accel * (total - s);
    return peak();
  }
};

/// Whole rocking cycles completed `elapsed` ticks into a program, at most `cycles`: an integer
/// division, exact at any device time (no allowance to tune).
std::int64_t whole_cycles(SimTicks elapsed, SimTicks period, int cycles) {
  return std::clamp<std::int64_t>(elapsed / period, 0, cycles);
}

}  // namespace

TiltTable::TiltTable(const TiltOptions& options) : options_(options), rng_(options.seed) {}

bool TiltTable::drop_response() {
  const double p = options_.faults.drop_response_probability;
  return p > 0 && std::uniform_real_distribution<double>(0, 1)(rng_) < p;
}

double TiltTable::angle_at(SimTicks time) const {
  if (!motion_) return angle_deg_;
  const Motion& m = *motion_;
  const SimTicks elapsed = std::clamp<SimTicks>(time - m.start, 0, m.duration);
  const double s = sim_seconds(elapsed);
  if (m.kind == "rock") {
    const double phase = sim_seconds(elapsed % m.period) / sim_seconds(m.period);
    return m.from_deg + m.amplitude * std::sin(2 * std::numbers::pi * phase);
  }
  if (m.kind == "home") {
    const double travel_s = sim_seconds(m.duration) - options_.homing_extra_s;
    return m.from_deg + (m.to_deg - m.from_deg) * std::min(1.0, s / std::max(kSimTickS, travel_s));
  }
  const double direction = m.to_deg >= m.from_deg ? 1 : -1;
  const Trapezoid profile{std::abs(m.to_deg - m.from_deg), m.speed, m.accel};
  return m.from_deg + direction * profile.position(s);
}

double TiltTable::velocity_at(SimTicks time) const {
  if (!motion_) return 0;
  const Motion& m = *motion_;
  const SimTicks elapsed = time - m.start;
  if (elapsed <= 0 || elapsed >= m.duration) return 0;
  const double s = sim_seconds(elapsed);
  if (m.kind == "rock") {
    const double w = 2 * std::numbers::pi / sim_seconds(m.period);
    return m.amplitude * w * std::cos(w * sim_seconds(elapsed % m.period));
  }
  if (m.kind == "home")
    return m.to_deg >= m.from_deg ? options_.homing_speed_deg_s : -options_.homing_speed_deg_s;
  const double direction = m.to_deg >= m.from_deg ? 1 : -1;
  return direction * Trapezoid{std::abs(m.to_deg - m.from_deg), m.speed, m.accel}.velocity(s);
}

void TiltTable::advance(const SimTime& now) {
  now_ = now.device_ticks;
  if (!motion_) return;
  const Motion& m = *motion_;
  if (m.kind == "rock") {
    rock_cycles_done_ =
        whole_cycles(std::min(now_, m.start + m.duration) - m.start, m.period, m.cycles);
  }
  if (m.fault_at >= 0 && now_ >= m.fault_at) {
    fault_ = t::FaultCode::kDriveFault;
    end(m.fault_at, t::State::kFault, "fault");
    homed_ = false;
    return;
  }
  if (now_ >= m.start + m.duration) {
    const bool homing = m.kind == "home";
    end(m.start + m.duration, t::State::kIdle, "done");
    if (homing) homed_ = true;
  }
}

void TiltTable::end(SimTicks at, t::State next, const std::string& result) {
  const Motion m = *motion_;
  // A motion that ran to its end is where it was going (the tick-rounded duration of a move
  // may stop a hair short of the profile's end).
  const double angle = result == "done" ? m.to_deg : angle_at(at);
  if (m.kind == "rock") rock_cycles_done_ = whole_cycles(at - m.start, m.period, m.cycles);
  motion_.reset();
  angle_deg_ = angle;
  state_ = next;
  if (result == "done") ++move_counter_;
  if (options_.on_move) {
    options_.on_move(
        {motions_, m.kind, m.from_deg, angle, sim_seconds(m.start), sim_seconds(at), result});
  }
}

void TiltTable::begin(Motion motion, bool counts_as_move) {
  ++motions_;
  if (counts_as_move) {
    ++moves_;
    if (moves_ == options_.faults.fault_at_move)
      motion.fault_at = motion.start + motion.duration / 2;
  }
  motion_ = std::move(motion);
}

std::int64_t TiltTable::read_value(const modbus::RegisterSpec& spec) const {
  switch (spec.address) {
    case t::kDeviceType:
      return t::kDeviceTypeValue;
    case t::kFirmwareVersion:
      return t::kFirmwareVersionValue;
    case t::kState:
      return static_cast<std::int64_t>(state_);
    case t::kFlags:
      return (homed_ ? t::kFlagHomed : 0) | (motion_ ? t::kFlagMoving : 0) |
             (state_ == t::State::kFault ? t::kFlagFault : 0) |
             (state_ == t::State::kEstopped ? t::kFlagEstop : 0);
    case t::kAngleCdeg:
      return raw_clamped(t::kAngleCdeg, angle_at(now_));
    case t::kVelocityCdegPerS:
      return raw_clamped(t::kVelocityCdegPerS, velocity_at(now_));
    case t::kFaultCode:
      return static_cast<std::int64_t>(fault_);
    case t::kMoveCounter:
      return move_counter_;
    case t::kRockCyclesDone:
      return rock_cycles_done_;
    case t::kTargetCdeg:
      return target_;
    case t::kSpeedCdegPerS:
      return speed_;
    case t::kAccelCdegPerS2:
      return accel_;
    case t::kRockAmplitudeCdeg:
      return rock_amplitude_;
    case t::kRockPeriodMs:
      return rock_period_ms_;
    case t::kRockCycles:
      return rock_cycles_;
    default:
      return 0;
  }
}

ExceptionCode TiltTable::write_value(const modbus::RegisterSpec& spec, std::int64_t raw,
                                     const SimTime& now) {
  switch (spec.address) {
    case t::kTargetCdeg:
      target_ = raw;
      break;
    case t::kSpeedCdegPerS:
      speed_ = raw;
      break;
    case t::kAccelCdegPerS2:
      accel_ = raw;
      break;
    case t::kRockAmplitudeCdeg:
      rock_amplitude_ = raw;
      break;
    case t::kRockPeriodMs:
      rock_period_ms_ = raw;
      break;
    case t::kRockCycles:
      rock_cycles_ = raw;
      break;
    case t::kCommand:
      return command(raw, now);
    default:
      return ExceptionCode::kIllegalDataAddress;
  }
  return ExceptionCode::kNone;
}

ExceptionCode TiltTable::command(std::int64_t value, const SimTime& now) {
  const bool latched = state_ == t::State::kFault || state_ == t::State::kEstopped;
  const double angle = angle_at(now.device_ticks);
  switch (value) {
    case t::kCommandMove:
    case t::kCommandRock: {
      if (latched || !homed_) return ExceptionCode::kServerDeviceFailure;
      if (motion_) return ExceptionCode::kServerDeviceBusy;
      Motion m;
      m.start = now.device_ticks;
      m.from_deg = angle;
      if (value == t::kCommandMove) {
        m.kind = "move";
        m.to_deg = value_of(t::kTargetCdeg, target_);
        m.speed = value_of(t::kSpeedCdegPerS, speed_);
        m.accel = value_of(t::kAccelCdegPerS2, accel_);
        m.duration =
            sim_ticks(Trapezoid{std::abs(m.to_deg - m.from_deg), m.speed, m.accel}.duration());
        state_ = t::State::kMoving;
      } else {
        m.kind = "rock";
        m.to_deg = angle;
        m.amplitude = value_of(t::kRockAmplitudeCdeg, rock_amplitude_);
        m.period = rock_period_ms_ * kSimTicksPerMs;
        m.cycles = static_cast<int>(rock_cycles_);
        const double peak_speed = m.amplitude * 2 * std::numbers::pi / sim_seconds(m.period);
        if (m.period <= 0 || peak_speed > value_of(t::kSpeedCdegPerS, speed_) + 1e-9 ||
            std::abs(angle) + m.amplitude > 45.0) {
          return ExceptionCode::kIllegalDataValue;  // faster than the speed limit or off range
        }
        m.duration = m.period * m.cycles;
        rock_cycles_done_ = 0;
        state_ = t::State::kRocking;
      }
      begin(std::move(m), true);
      return ExceptionCode::kNone;
    }
    case t::kCommandHome: {
      if (latched) return ExceptionCode::kServerDeviceFailure;
      if (motion_) return ExceptionCode::kServerDeviceBusy;
      Motion m;
      m.kind = "home";
      m.start = now.device_ticks;
      m.from_deg = angle;
      m.to_deg = 0;
      m.duration =
          sim_ticks(std::abs(angle) / options_.homing_speed_deg_s + options_.homing_extra_s);
      homed_ = false;
      state_ = t::State::kHoming;
      begin(std::move(m), false);
      return ExceptionCode::kNone;
    }
    case t::kCommandStop:
      if (motion_) end(now.device_ticks, t::State::kIdle, "stopped");
      return ExceptionCode::kNone;
    case t::kCommandEstop:
      if (motion_) {
        end(now.device_ticks, t::State::kEstopped, "estop");
      } else {
        state_ = t::State::kEstopped;
      }
      homed_ = false;
      return ExceptionCode::kNone;
    case t::kCommandClear:
      if (motion_) return ExceptionCode::kServerDeviceBusy;
      state_ = t::State::kIdle;
      fault_ = t::FaultCode::kNone;
      return ExceptionCode::kNone;
    default:
      return ExceptionCode::kIllegalDataValue;
  }
}

}  // namespace flexcast::sim
