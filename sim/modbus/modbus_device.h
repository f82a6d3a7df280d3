#pragma once
// What the Modbus servers (TCP, RTU) need from a simulated device: table-checked register reads
// and writes at a point in time, a clock tick, and whether the next reply is lost (fault).

#include <cstdint>
#include <span>

#include "firmware_protocols/modbus/register_map.h"
#include "sim/sim_clock.h"

namespace flexcast::sim {

/// A simulated Modbus device serving holding registers described by a RegisterTable.
class ModbusDevice {
 public:
  virtual ~ModbusDevice() = default;

  /// Function 3: reads `count` registers from `address` into `out`; kNone or the exception.
  modbus::ExceptionCode read_registers(std::uint16_t address, std::uint16_t count,
                                       std::uint16_t* out, const SimTime& now);
  /// Functions 6 and 16: writes `words` from `address`; kNone or the exception.
  modbus::ExceptionCode write_registers(std::uint16_t address, std::span<const std::uint16_t> words,
                                        const SimTime& now);
  /// Runs the physical model up to `now` (also called before every request).
  virtual void advance(const SimTime& now) = 0;
  /// Draws the drop-response fault for the reply being sent: true = send nothing.
  virtual bool drop_response() = 0;
  /// The register table the device serves.
  virtual modbus::RegisterTable table() const = 0;

 protected:
  /// Raw value of a readable register now.
  virtual std::int64_t read_value(const modbus::RegisterSpec& spec) const = 0;
  /// Applies a range-checked write; returns kNone or the exception the device answers.
  virtual modbus::ExceptionCode write_value(const modbus::RegisterSpec& spec, std::int64_t raw,
                                            const SimTime& now) = 0;
  /// Called for every request, valid or not (communication watchdog).
  virtual void on_request(const SimTime&) {}
};

}  // namespace flexcast::sim
