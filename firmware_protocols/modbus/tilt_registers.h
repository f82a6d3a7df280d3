#pragma once
// Register map of the tilt table that rocks filled molds to release bubbles, Modbus RTU (its own
// slave id on the dispenser's line) or TCP. Published as modbus/tilt_table.csv and README.md.
//
//   not homed ──home──► homing ──► idle ◄──done── moving ◄──move── idle
//                                   │  ▲                            (needs homed)
//                                   │  └──done── rocking ◄──rock── idle
//   any ──e-stop──► estopped ──clear──► idle (not homed)
//   moving/rocking ──drive fault──► fault ──clear──► idle (not homed)

#include <array>
#include <cstdint>

#include "firmware_protocols/modbus/register_map.h"

namespace flexcast::modbus::tilt {

/// Register addresses (holding registers).
enum Address : std::uint16_t {
  kDeviceType = 0,          ///< constant kDeviceTypeValue
  kFirmwareVersion = 1,     ///< major × 256 + minor
  kState = 2,               ///< State
  kFlags = 3,               ///< FlagBit set
  kAngleCdeg = 4,           ///< i16: table angle, 0.01°
  kVelocityCdegPerS = 5,    ///< i16: angular velocity, 0.01°/s
  kFaultCode = 6,           ///< FaultCode of the last fault
  kMoveCounter = 7,         ///< u32: moves, rocks and homings completed
  kRockCyclesDone = 9,      ///< rocking cycles completed by the running (or last) program
  kTargetCdeg = 16,         ///< i16: target of the next move, 0.01°
  kSpeedCdegPerS = 17,      ///< speed limit of moves, 0.01°/s
  kAccelCdegPerS2 = 18,     ///< acceleration limit, 0.01°/s²
  kRockAmplitudeCdeg = 19,  ///< rocking amplitude around the current angle, 0.01°
  kRockPeriodMs = 20,       ///< rocking period, ms
  kRockCycles = 21,         ///< rocking cycles
  kCommand = 22,            ///< write a Command magic value
};

/// Value of kDeviceType ("TT").
inline constexpr std::uint16_t kDeviceTypeValue = 0x5454;
/// Value of kFirmwareVersion (1.0).
inline constexpr std::uint16_t kFirmwareVersionValue = 0x0100;

/// Values of kState.
enum class State : std::uint16_t {
  kIdle = 0,      ///< standing still
  kHoming = 1,    ///< searching the reference switch
  kMoving = 2,    ///< moving to target
  kRocking = 3,   ///< running the rocking program
  kFault = 4,     ///< drive fault; write kCommandClear, then home
  kEstopped = 5,  ///< emergency-stopped; write kCommandClear, then home
};

/// Bits of kFlags.
enum FlagBit : std::uint16_t {
  kFlagHomed = 1 << 0,   ///< the angle is referenced
  kFlagMoving = 1 << 1,  ///< the table is in motion
  kFlagFault = 1 << 2,   ///< a drive fault is latched
  kFlagEstop = 1 << 3,   ///< an emergency stop is latched
};

/// Values of kFaultCode.
enum class FaultCode : std::uint16_t {
  kNone = 0,        ///< no fault
  kDriveFault = 1,  ///< motor drive fault (following error)
};

/// Magic values of kCommand; any other value gets exception 3 (illegal data value). Commands
/// the current state forbids (move before homing, anything while latched) get exception 4.
enum Command : std::uint16_t {
  kCommandMove = 0x4D56,   ///< "MV": move to target_cdeg (needs homed)
  kCommandRock = 0x524B,   ///< "RK": rock around the current angle (needs homed)
  kCommandHome = 0x484D,   ///< "HM": reference the angle, ends at 0°
  kCommandStop = 0x5354,   ///< "ST": decelerate and stop
  kCommandEstop = 0x4553,  ///< "ES": stop at once and latch kEstopped
  kCommandClear = 0x434C,  ///< "CL": clear a fault or e-stop (the table must be homed again)
};

/// The published table.
inline constexpr std::array kRegisters = {
    RegisterSpec{kDeviceType, "device_type", RegisterType::kU16, Access::kRead, "", 1, 0, 65535,
                 "constant 0x5454 (\"TT\")"},
    RegisterSpec{kFirmwareVersion, "firmware_version", RegisterType::kU16, Access::kRead, "", 1, 0,
                 65535, "major*256+minor"},
    RegisterSpec{kState, "state", RegisterType::kU16, Access::kRead, "", 1, 0, 5,
                 "0 idle; 1 homing; 2 moving; 3 rocking; 4 fault; 5 e-stopped"},
    RegisterSpec{kFlags, "flags", RegisterType::kU16, Access::kRead, "", 1, 0, 15,
                 "bits: 0 homed; 1 moving; 2 fault; 3 e-stop"},
    RegisterSpec{kAngleCdeg, "angle_cdeg", RegisterType::kI16, Access::kRead, "deg", 0.01, -4500,
                 4500, "table angle"},
    RegisterSpec{kVelocityCdegPerS, "velocity_cdeg_per_s", RegisterType::kI16, Access::kRead,
                 "deg/s", 0.01, -9000, 9000, "angular velocity"},
    RegisterSpec{kFaultCode, "fault_code", RegisterType::kU16, Access::kRead, "", 1, 0, 1,
                 "0 none; 1 drive fault"},
    RegisterSpec{kMoveCounter, "move_counter", RegisterType::kU32, Access::kRead, "", 1, 0,
                 4294967295, "moves, rocking programs and homings completed"},
    RegisterSpec{kRockCyclesDone, "rock_cycles_done", RegisterType::kU16, Access::kRead, "", 1, 0,
                 65535, "cycles completed by the running or last rocking program"},
    RegisterSpec{kTargetCdeg, "target_cdeg", RegisterType::kI16, Access::kReadWrite, "deg", 0.01,
                 -4500, 4500, "target angle of the next move"},
    RegisterSpec{kSpeedCdegPerS, "speed_cdeg_per_s", RegisterType::kU16, Access::kReadWrite,
                 "deg/s", 0.01, 10, 9000, "speed limit (default 3000 = 30 deg/s)"},
    RegisterSpec{kAccelCdegPerS2, "accel_cdeg_per_s2", RegisterType::kU16, Access::kReadWrite,
                 "deg/s2", 0.01, 10, 36000, "acceleration limit (default 9000 = 90 deg/s2)"},
    RegisterSpec{kRockAmplitudeCdeg, "rock_amplitude_cdeg", RegisterType::kU16, Access::kReadWrite,
                 "deg", 0.01, 0, 3000, "rocking amplitude (default 500)"},
    RegisterSpec{kRockPeriodMs, "rock_period_ms", RegisterType::kU16, Access::kReadWrite, "ms", 1,
                 200, 60000, "rocking period (default 2000)"},
    RegisterSpec{kRockCycles, "rock_cycles", RegisterType::kU16, Access::kReadWrite, "", 1, 1,
                 10000, "rocking cycles per program (default 10)"},
    RegisterSpec{kCommand, "command", RegisterType::kU16, Access::kWrite, "", 1, 0, 65535,
                 "0x4D56 move; 0x524B rock; 0x484D home; 0x5354 stop; 0x4553 e-stop; 0x434C clear; "
                 "reads 0"},
};

}  // namespace flexcast::modbus::tilt
