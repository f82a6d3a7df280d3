#include "sim/modbus/resin_dispenser.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

namespace flexcast::sim {
namespace d = modbus::dispenser;
using modbus::ExceptionCode;

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kRatioErrorFactor = 0.9;  // B pump delivers 10 % too little
constexpr double kUlPerMl = 1000.0;        // the registers count µL, the options say mL
constexpr SimTicks kSimTicksPerMs = kSimTicksPerS / 1000;

const modbus::RegisterSpec& spec(std::uint16_t address) {
  return *modbus::find_register(d::kRegisters, address);
}
}  // namespace

ResinDispenser::ResinDispenser(const DispenserOptions& options)
    : options_(options), rng_(options.seed) {
  reservoir_a_ul_ = options.faults.reservoir_a_ml * kUlPerMl;
  reservoir_b_ul_ = options.faults.reservoir_b_ml * kUlPerMl;
  load_nv();
}

bool ResinDispenser::drop_response() {
  const double p = options_.faults.drop_response_probability;
  return p > 0 && std::uniform_real_distribution<double>(0, 1)(rng_) < p;
}

void ResinDispenser::load_nv() {
  if (options_.nv_path.empty()) return;
  std::ifstream in(options_.nv_path);
  if (!in) return;
  const auto json = nlohmann::json::parse(in, nullptr, false);
  if (json.is_discarded()) return;
  last_shot_id_ = json.value("last_shot_id", 0u);
  shot_counter_ = json.value("shot_counter", 0u);
  total_a_ul_ = json.value("total_a_ul", 0.0);
  total_b_ul_ = json.value("total_b_ul", 0.0);
}

void ResinDispenser::save_nv() const {
  if (options_.nv_path.empty()) return;
  const nlohmann::json json = {{"last_shot_id", last_shot_id_},
                               {"shot_counter", shot_counter_},
                               {"total_a_ul", total_a_ul_},
                               {"total_b_ul", total_b_ul_}};
  const std::string tmp = options_.nv_path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << json.dump(2) << "\n";
  }
  std::error_code ec;
  std::filesystem::rename(tmp, options_.nv_path, ec);
}

double ResinDispenser::dose_pressure_bar() const {
  return options_.base_pressure_bar + options_.pressure_bar_per_ml_s * (flow_ul_s_ / kUlPerMl);
}

void ResinDispenser::delivered(double at_s, double& a_ul, double& b_ul) const {
  a_ul = b_ul = 0;
  if (!op_ || at_s <= op_->dose_start_s) return;
  const double dt = at_s - op_->dose_start_s;
  a_ul = std::min(op_->flow_a_ul_s * dt, op_->reservoir_a_at_dose);
  b_ul = std::min(op_->flow_b_ul_s * dt, op_->reservoir_b_at_dose);
}

void ResinDispenser::on_request(const SimTime& now) {
  last_request_wall_ticks_ = now.wall_ticks;
}

void ResinDispenser::advance(const SimTime& now) {
  now_s_ = now.device_s();
  double watchdog_s = kInf;
  const SimTicks watchdog_ticks = watchdog_ms_ * kSimTicksPerMs;
  if (watchdog_ms_ > 0 && now.wall_ticks - last_request_wall_ticks_ > watchdog_ticks) {
    watchdog_s = sim_seconds(last_request_wall_ticks_ + watchdog_ticks) * options_.time_scale;
  }
  if (op_) {
    const Operation& op = *op_;
    const double total_flow =
        op.flow_a_ul_s + op.flow_b_ul_s / (op.ratio_error ? kRatioErrorFactor : 1.0);
    // Events in device time; the earliest that is due ends the operation.
    const double full_s = op.dose_start_s + op.target_ul / total_flow;
    const double stall_s =
        op.stall_at_ul >= 0 ? op.dose_start_s + op.stall_at_ul / total_flow : kInf;
    const double empty_a_s =
        op.flow_a_ul_s > 0 ? op.dose_start_s + op.reservoir_a_at_dose / op.flow_a_ul_s : kInf;
    const double empty_b_s =
        op.flow_b_ul_s > 0 ? op.dose_start_s + op.reservoir_b_at_dose / op.flow_b_ul_s : kInf;
    const double over_s =
        dose_pressure_bar() > modbus::to_value(spec(d::kPressureCbar), d::kOverpressureCbar)
            ? op.dose_start_s
            : kInf;
    const double first = std::min({full_s, stall_s, empty_a_s, empty_b_s, over_s, watchdog_s});
    if (first <= now.device_s()) {
      if (first == watchdog_s) {
        finish(first, d::kAlarmWatchdog, "watchdog");
      } else if (first == over_s) {
        finish(first, d::kAlarmOverpressure, "overpressure");
      } else if (first == stall_s) {
        finish(first, d::kAlarmMotorStall, "stall");
      } else if (first == empty_a_s || first == empty_b_s) {
        const std::uint16_t low =
            first == empty_a_s ? d::kAlarmReservoirALow : d::kAlarmReservoirBLow;
        finish(first, d::kAlarmAirInLine | low, "empty");
      } else {
        finish(first, op.ratio_error ? d::kAlarmRatioDeviation : 0,
               op.ratio_error ? "ratio" : "done");
      }
    } else if (now.device_s() >= op.dose_start_s && state_ == d::State::kPriming) {
      state_ = d::State::kDosing;
    }
  } else if (watchdog_s <= now.device_s() && state_ != d::State::kAlarm) {
    latched_alarms_ |= d::kAlarmWatchdog;
    state_ = d::State::kAlarm;
  }
}

void ResinDispenser::finish(double at_s, std::uint16_t alarm, const std::string& result) {
  double a = 0, b = 0;
  delivered(at_s, a, b);
  const Operation op = *op_;
  op_.reset();
  reservoir_a_ul_ = std::max(0.0, op.reservoir_a_at_dose - a);
  reservoir_b_ul_ = std::max(0.0, op.reservoir_b_at_dose - b);
  total_a_ul_ += a;
  total_b_ul_ += b;
  latched_alarms_ |= alarm;
  state_ = (alarm & d::kStoppingAlarms) ? d::State::kAlarm : d::State::kIdle;
  if (op.is_shot) {
    last_shot_ul_ = a + b;
    save_nv();
    if (options_.on_shot) options_.on_shot({op.shot_id, a, b, op.start_s, at_s, result});
  }
}

std::int64_t ResinDispenser::read_value(const modbus::RegisterSpec& spec) const {
  double a = 0, b = 0;
  delivered(now_s_, a, b);
  const double res_a = op_ ? op_->reservoir_a_at_dose - a : reservoir_a_ul_;
  const double res_b = op_ ? op_->reservoir_b_at_dose - b : reservoir_b_ul_;
  const double low = options_.reservoir_capacity_ml * kUlPerMl * 0.05;
  auto ul = [](double v) { return static_cast<std::int64_t>(std::llround(std::max(0.0, v))); };
  switch (spec.address) {
    case d::kDeviceType:
      return d::kDeviceTypeValue;
    case d::kFirmwareVersion:
      return d::kFirmwareVersionValue;
    case d::kState:
      return static_cast<std::int64_t>(state_);
    case d::kAlarms:
      return latched_alarms_ | (res_a < low ? d::kAlarmReservoirALow : 0) |
             (res_b < low ? d::kAlarmReservoirBLow : 0);
    case d::kLastShotId:
      return last_shot_id_;
    case d::kShotCounter:
      return shot_counter_;
    case d::kTotalAUl:
      return ul(total_a_ul_ + a);
    case d::kTotalBUl:
      return ul(total_b_ul_ + b);
    case d::kReservoirAUl:
      return ul(res_a);
    case d::kReservoirBUl:
      return ul(res_b);
    case d::kPressureCbar: {
      if (!op_) return 0;
      const double ramp = std::clamp((now_s_ - op_->start_s) / options_.prime_s, 0.0, 1.0);
      return modbus::to_raw(spec, dose_pressure_bar() * ramp);  // the register being read
    }
    case d::kShotDispensedUl:
      return op_ && op_->is_shot ? ul(a + b) : ul(last_shot_ul_);
    case d::kReservoirCapacityUl:
      return ul(options_.reservoir_capacity_ml * kUlPerMl);
    case d::kRefillVolumeUl:
      return refill_volume_ul_;
    case d::kRatioA:
      return ratio_a_;
    case d::kRatioB:
      return ratio_b_;
    case d::kShotVolumeUl:
      return shot_volume_ul_;
    case d::kFlowRateUlPerS:
      return flow_ul_s_;
    case d::kShotId:
      return shot_id_;
    case d::kPurgeVolumeUl:
      return purge_volume_ul_;
    case d::kWatchdogMs:
      return watchdog_ms_;
    default:
      return 0;
  }
}

ExceptionCode ResinDispenser::write_value(const modbus::RegisterSpec& spec, std::int64_t raw,
                                          const SimTime& now) {
  switch (spec.address) {
    case d::kRatioA:
      ratio_a_ = raw;
      break;
    case d::kRatioB:
      ratio_b_ = raw;
      break;
    case d::kShotVolumeUl:
      shot_volume_ul_ = raw;
      break;
    case d::kFlowRateUlPerS:
      flow_ul_s_ = raw;
      break;
    case d::kShotId:
      shot_id_ = raw;
      break;
    case d::kPurgeVolumeUl:
      purge_volume_ul_ = raw;
      break;
    case d::kWatchdogMs:
      watchdog_ms_ = raw;
      break;
    case d::kRefillVolumeUl:
      refill_volume_ul_ = raw;
      break;
    case d::kCommand:
      return command(raw, now);
    default:
      return ExceptionCode::kIllegalDataAddress;
  }
  return ExceptionCode::kNone;
}

ExceptionCode ResinDispenser::command(std::int64_t value, const SimTime& now) {
  const bool busy =
      state_ == d::State::kPriming || state_ == d::State::kDosing || state_ == d::State::kPurging;
  switch (value) {
    case d::kCommandStartShot:
      if (busy) return ExceptionCode::kServerDeviceBusy;
      if (state_ == d::State::kAlarm) return ExceptionCode::kServerDeviceFailure;
      if (shot_id_ <= static_cast<std::int64_t>(last_shot_id_))
        return ExceptionCode::kNone;  // done before
      start_operation(true, now);
      return ExceptionCode::kNone;
    case d::kCommandPurge:
      if (busy) return ExceptionCode::kServerDeviceBusy;
      if (state_ == d::State::kAlarm) return ExceptionCode::kServerDeviceFailure;
      if (purge_volume_ul_ > 0) start_operation(false, now);
      return ExceptionCode::kNone;
    case d::kCommandStop:
      if (op_) finish(now.device_s(), 0, "stopped");
      return ExceptionCode::kNone;
    case d::kCommandClearAlarm: {
      if (busy) return ExceptionCode::kServerDeviceBusy;
      latched_alarms_ = 0;
      if (reservoir_a_ul_ <= 0) latched_alarms_ |= d::kAlarmAirInLine | d::kAlarmReservoirALow;
      if (reservoir_b_ul_ <= 0) latched_alarms_ |= d::kAlarmAirInLine | d::kAlarmReservoirBLow;
      if (latched_alarms_ & d::kStoppingAlarms) return ExceptionCode::kServerDeviceFailure;
      state_ = d::State::kIdle;
      return ExceptionCode::kNone;
    }
    case d::kCommandRefillA:
    case d::kCommandRefillB:
      if (busy) return ExceptionCode::kServerDeviceBusy;
      return refill(value == d::kCommandRefillA ? reservoir_a_ul_ : reservoir_b_ul_);
    default:
      return ExceptionCode::kIllegalDataValue;
  }
}

ExceptionCode ResinDispenser::refill(double& reservoir_ul) {
  const double capacity_ul = options_.reservoir_capacity_ml * kUlPerMl;
  if (reservoir_ul + static_cast<double>(refill_volume_ul_) > capacity_ul + 0.5)
    return ExceptionCode::kIllegalDataValue;  // would overflow: pour less
  reservoir_ul = std::min(capacity_ul, reservoir_ul + static_cast<double>(refill_volume_ul_));
  return ExceptionCode::kNone;
}

void ResinDispenser::start_operation(bool is_shot, const SimTime& now) {
  Operation op;
  op.is_shot = is_shot;
  op.start_s = now.device_s();
  op.dose_start_s = now.device_s() + options_.prime_s;
  op.target_ul = static_cast<double>(is_shot ? shot_volume_ul_ : purge_volume_ul_);
  const double share_a = static_cast<double>(ratio_a_) / static_cast<double>(ratio_a_ + ratio_b_);
  op.flow_a_ul_s = flow_ul_s_ * share_a;
  op.flow_b_ul_s = flow_ul_s_ * (1 - share_a);
  op.reservoir_a_at_dose = reservoir_a_ul_;
  op.reservoir_b_at_dose = reservoir_b_ul_;
  if (is_shot) {
    ++shots_started_;
    op.shot_id = static_cast<std::uint32_t>(shot_id_);
    last_shot_id_ = op.shot_id;  // executed once, even if it ends in an alarm
    ++shot_counter_;
    last_shot_ul_ = 0;
    if (shots_started_ == options_.faults.stall_at_shot) op.stall_at_ul = op.target_ul / 2;
    if (shots_started_ == options_.faults.ratio_error_at_shot) {
      op.ratio_error = true;
      op.flow_b_ul_s *= kRatioErrorFactor;
    }
    save_nv();
  }
  state_ = is_shot ? d::State::kPriming : d::State::kPurging;
  op_ = op;
}

}  // namespace flexcast::sim
