#pragma once
// Register map of the two-component resin meter-mix dispenser (e.g. for Smooth-Cast 300-series
// urethanes), Modbus RTU 19200 8E1 or TCP. Published as modbus/dispenser.csv and modbus/README.md.
//
// A shot: write ratio, shot_volume_ul, flow_rate_ul_s and a new shot_id, then kCommandStartShot.
//   idle ──start──► priming ──► dosing ──done──► idle      (last_shot_id = shot_id, counters up)
//     │                 └──────────┴──stall/empty/watchdog──► alarm ──clear──► idle
//     ├──purge──► purging ──► idle
//     └──refill A/B (idle or alarm): reservoir += refill_volume_ul, never above the capacity
// A shot id is executed at most once: a start whose shot_id is not above last_shot_id is
// acknowledged and does nothing, so a host may retry after a lost reply without pouring twice.

#include <array>
#include <cstdint>

#include "firmware_protocols/modbus/register_map.h"

namespace flexcast::modbus::dispenser {

/// Register addresses (holding registers).
enum Address : std::uint16_t {
  kDeviceType = 0,            ///< constant kDeviceTypeValue
  kFirmwareVersion = 1,       ///< major × 256 + minor
  kState = 2,                 ///< State
  kAlarms = 3,                ///< AlarmBit set
  kLastShotId = 4,            ///< u32: id of the last executed shot (non-volatile)
  kShotCounter = 6,           ///< u32: executed shots since manufacture (non-volatile)
  kTotalAUl = 8,              ///< u32: component A dispensed since manufacture, µL
  kTotalBUl = 10,             ///< u32: component B dispensed since manufacture, µL
  kReservoirAUl = 12,         ///< u32: component A left in its reservoir, µL
  kReservoirBUl = 14,         ///< u32: component B left in its reservoir, µL
  kPressureCbar = 16,         ///< mix-head pressure, 0.01 bar
  kShotDispensedUl = 17,      ///< u32: A+B dispensed by the running (or last) shot, µL
  kReservoirCapacityUl = 19,  ///< u32: capacity of each reservoir, µL
  kRatioA = 32,               ///< parts of A, 0.01 parts
  kRatioB = 33,               ///< parts of B, 0.01 parts
  kShotVolumeUl = 34,         ///< u32: A+B volume of the next shot, µL
  kFlowRateUlPerS = 36,       ///< u32: A+B flow rate, µL/s
  kShotId = 38,               ///< u32: host-chosen id of the next shot (must increase)
  kPurgeVolumeUl = 40,        ///< u32: volume a purge pushes through the mixer, µL
  kWatchdogMs = 42,           ///< communication watchdog, ms; 0 disables it
  kCommand = 43,              ///< write a Command magic value
  kRefillVolumeUl = 44,       ///< u32: volume the next refill command adds, µL
};

/// Value of kDeviceType ("DP").
inline constexpr std::uint16_t kDeviceTypeValue = 0x4450;
/// Value of kFirmwareVersion (1.2).
inline constexpr std::uint16_t kFirmwareVersionValue = 0x0102;

/// Values of kState.
enum class State : std::uint16_t {
  kIdle = 0,     ///< ready for a shot
  kPriming = 1,  ///< building pressure before dosing
  kDosing = 2,   ///< pumping the shot
  kPurging = 3,  ///< pushing purge_volume_ul through the static mixer
  kAlarm = 4,    ///< stopped; see kAlarms, write kCommandClearAlarm
};

/// Bits of kAlarms.
enum AlarmBit : std::uint16_t {
  kAlarmReservoirALow = 1 << 0,   ///< reservoir A below 5 % (warning), or empty during a shot
  kAlarmReservoirBLow = 1 << 1,   ///< reservoir B below 5 % (warning), or empty during a shot
  kAlarmOverpressure = 1 << 2,    ///< mix-head pressure above 10 bar (flow too high): stops
  kAlarmRatioDeviation = 1 << 3,  ///< delivered A:B off the set ratio by more than 2 %
  kAlarmMotorStall = 1 << 4,      ///< a pump motor stalled: stops
  kAlarmAirInLine = 1 << 5,       ///< a reservoir ran dry during a shot: stops
  kAlarmWatchdog = 1 << 6,        ///< no request for kWatchdogMs: stops
};
/// Warning bits: reported, the pump keeps working.
inline constexpr std::uint16_t kWarningBits = kAlarmReservoirALow | kAlarmReservoirBLow;
/// Alarm bits that stop the pump and put it in State::kAlarm.
inline constexpr std::uint16_t kStoppingAlarms =
    kAlarmOverpressure | kAlarmMotorStall | kAlarmAirInLine | kAlarmWatchdog | kAlarmRatioDeviation;

/// Magic values of kCommand; any other value gets exception 3 (illegal data value).
enum Command : std::uint16_t {
  kCommandStartShot = 0x5AA5,   ///< run the shot described by the set points (once per shot_id)
  kCommandPurge = 0x5555,       ///< purge purge_volume_ul at the set ratio
  kCommandClearAlarm = 0xAAAA,  ///< leave State::kAlarm (only when the cause is gone)
  kCommandStop = 0x0F0F,        ///< stop a shot or purge now (the shot stays executed)
  kCommandRefillA = 0x5241,     ///< add refill_volume_ul to reservoir A ("RA")
  kCommandRefillB = 0x5242,     ///< add refill_volume_ul to reservoir B ("RB")
};

/// Pressure above which kAlarmOverpressure trips, 0.01 bar.
inline constexpr std::int64_t kOverpressureCbar = 1000;

/// The published table.
inline constexpr std::array kRegisters = {
    RegisterSpec{kDeviceType, "device_type", RegisterType::kU16, Access::kRead, "", 1, 0, 65535,
                 "constant 0x4450 (\"DP\")"},
    RegisterSpec{kFirmwareVersion, "firmware_version", RegisterType::kU16, Access::kRead, "", 1, 0,
                 65535, "major*256+minor"},
    RegisterSpec{kState, "state", RegisterType::kU16, Access::kRead, "", 1, 0, 4,
                 "0 idle; 1 priming; 2 dosing; 3 purging; 4 alarm"},
    RegisterSpec{kAlarms, "alarms", RegisterType::kU16, Access::kRead, "", 1, 0, 127,
                 "bits: 0 reservoir A low; 1 reservoir B low; 2 overpressure; 3 ratio deviation; "
                 "4 motor stall; 5 air in line; 6 communication watchdog"},
    RegisterSpec{kLastShotId, "last_shot_id", RegisterType::kU32, Access::kRead, "", 1, 0,
                 4294967295,
                 "id of the last started shot, set at START even if it ends in an alarm "
                 "(non-volatile)"},
    RegisterSpec{kShotCounter, "shot_counter", RegisterType::kU32, Access::kRead, "", 1, 0,
                 4294967295, "executed shots (non-volatile)"},
    RegisterSpec{kTotalAUl, "total_a_ul", RegisterType::kU32, Access::kRead, "uL", 1, 0, 4294967295,
                 "component A dispensed in total (non-volatile)"},
    RegisterSpec{kTotalBUl, "total_b_ul", RegisterType::kU32, Access::kRead, "uL", 1, 0, 4294967295,
                 "component B dispensed in total (non-volatile)"},
    RegisterSpec{kReservoirAUl, "reservoir_a_ul", RegisterType::kU32, Access::kRead, "uL", 1, 0,
                 4294967295, "component A left in the reservoir"},
    RegisterSpec{kReservoirBUl, "reservoir_b_ul", RegisterType::kU32, Access::kRead, "uL", 1, 0,
                 4294967295, "component B left in the reservoir"},
    RegisterSpec{kPressureCbar, "pressure_cbar", RegisterType::kU16, Access::kRead, "bar", 0.01, 0,
                 65535, "mix-head pressure; above 1000 (10 bar) the overpressure alarm stops"},
    RegisterSpec{kShotDispensedUl, "shot_dispensed_ul", RegisterType::kU32, Access::kRead, "uL", 1,
                 0, 4294967295, "A+B dispensed by the running or last shot"},
    RegisterSpec{kReservoirCapacityUl, "reservoir_capacity_ul", RegisterType::kU32, Access::kRead,
                 "uL", 1, 0, 4294967295, "capacity of each reservoir (A and B)"},
    RegisterSpec{kRatioA, "ratio_a_centiparts", RegisterType::kU16, Access::kReadWrite, "parts",
                 0.01, 1, 10000, "mix ratio A:B by volume, A side (default 100 = 1 part)"},
    RegisterSpec{kRatioB, "ratio_b_centiparts", RegisterType::kU16, Access::kReadWrite, "parts",
                 0.01, 1, 10000, "mix ratio A:B by volume, B side (default 100 = 1 part)"},
    RegisterSpec{kShotVolumeUl, "shot_volume_ul", RegisterType::kU32, Access::kReadWrite, "uL", 1,
                 100, 2000000, "A+B volume of the next shot"},
    RegisterSpec{kFlowRateUlPerS, "flow_rate_ul_per_s", RegisterType::kU32, Access::kReadWrite,
                 "uL/s", 1, 100, 50000, "A+B flow rate of shots and purges"},
    RegisterSpec{kShotId, "shot_id", RegisterType::kU32, Access::kReadWrite, "", 1, 1, 4294967295,
                 "host-chosen id of the next shot; a start runs it only if above last_shot_id"},
    RegisterSpec{kPurgeVolumeUl, "purge_volume_ul", RegisterType::kU32, Access::kReadWrite, "uL", 1,
                 0, 200000, "A+B volume of a purge (default 5000)"},
    RegisterSpec{kWatchdogMs, "watchdog_ms", RegisterType::kU16, Access::kReadWrite, "ms", 1, 0,
                 60000, "stop with alarm 6 when no request arrives for this long; 0 = off"},
    RegisterSpec{kCommand, "command", RegisterType::kU16, Access::kWrite, "", 1, 0, 65535,
                 "0x5AA5 start shot; 0x5555 purge; 0xAAAA clear alarm; 0x0F0F stop; 0x5241 refill "
                 "A; 0x5242 refill B; reads 0"},
    RegisterSpec{kRefillVolumeUl, "refill_volume_ul", RegisterType::kU32, Access::kReadWrite, "uL",
                 1, 1, 100000000,
                 "volume a refill command adds; exception 3 if the reservoir would overflow"},
};

}  // namespace flexcast::modbus::dispenser
