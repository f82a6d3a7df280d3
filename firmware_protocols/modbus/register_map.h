#pragma once
// Describes a Modbus device's holding registers (function codes 3, 6, 16) as a constexpr table
// that drivers, simulators and the published CSV/Markdown pages share. Values travel as scaled
// integers in our own packing: 32-bit values use two registers, high word first.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace flexcast::modbus {

/// How a value is packed into 16-bit registers.
enum class RegisterType : std::uint8_t {
  kU16,  ///< one register, unsigned
  kI16,  ///< one register, two's complement
  kU32,  ///< two registers, unsigned, high word first
  kI32,  ///< two registers, two's complement, high word first
};

/// Who may read or write a register.
enum class Access : std::uint8_t {
  kRead,       ///< read-only: writes get exception 2 (illegal data address)
  kReadWrite,  ///< set point: reads return the last value written
  kWrite,      ///< command: reads return 0
};

/// One value of a device: where it lives, how it is packed, what it means.
struct RegisterSpec {
  std::uint16_t address;         ///< first register address as sent on the wire (0-based)
  std::string_view name;         ///< snake_case name with its unit, e.g. "shot_volume_ul"
  RegisterType type;             ///< packing
  Access access;                 ///< read-only, set point or command
  std::string_view unit;         ///< unit of raw × scale ("" for codes and bit fields)
  double scale;                  ///< engineering value = raw × scale
  std::int64_t min_raw;          ///< smallest raw value the device accepts or reports
  std::int64_t max_raw;          ///< largest raw value the device accepts or reports
  std::string_view description;  ///< what it is for; magic values and bits are listed here
};

/// Smallest unit id (slave address) of a Modbus server; 0 is the broadcast address.
inline constexpr int kMinUnitId = 1;
/// Largest unit id of a Modbus server; 248-255 are reserved.
inline constexpr int kMaxUnitId = 247;

/// A device's register table.
using RegisterTable = std::span<const RegisterSpec>;

/// Registers a value of `type` occupies (1 or 2).
constexpr int word_count(RegisterType type) {
  return type == RegisterType::kU32 || type == RegisterType::kI32 ? 2 : 1;
}

/// The register starting at `address`, or nullptr.
const RegisterSpec* find_register(RegisterTable table, std::uint16_t address);
/// The register named `name`, or nullptr.
const RegisterSpec* find_register(RegisterTable table, std::string_view name);

/// A register and the word of it that covers an address.
struct RegisterWord {
  const RegisterSpec* spec;  ///< the register
  int word;                  ///< 0 for the first (high) word, 1 for the second
};
/// The register covering `address` (also the second word of a 32-bit value), or nullopt.
std::optional<RegisterWord> register_at(RegisterTable table, std::uint16_t address);

/// Packs `raw` into word_count(type) registers at `words`.
void encode(RegisterType type, std::int64_t raw, std::uint16_t* words);
/// Unpacks word_count(type) registers at `words`.
std::int64_t decode(RegisterType type, const std::uint16_t* words);
/// Raw value for an engineering value (rounded to the nearest step of scale).
std::int64_t to_raw(const RegisterSpec& spec, double value);
/// Engineering value of a raw value.
double to_value(const RegisterSpec& spec, std::int64_t raw);
/// Factor from a register unit to `unit` ("uL" to "mL" is 0.001); 0 when they do not convert.
double unit_factor(std::string_view from, std::string_view to);
/// Engineering value of `raw` in `unit` (a "uL" register read in "mL"); NaN when not convertible.
double value_in(const RegisterSpec& spec, std::int64_t raw, std::string_view unit);
/// Raw value for `value` given in `unit` (mL for a "uL" register), rounded to the register's step.
std::int64_t raw_from(const RegisterSpec& spec, double value, std::string_view unit);
/// True when `raw` lies in [min_raw, max_raw].
bool in_range(const RegisterSpec& spec, std::int64_t raw);

/// Modbus exception codes a device answers with (0 = no exception).
enum class ExceptionCode : std::uint8_t {
  kNone = 0,                 ///< the request is valid
  kIllegalFunction = 1,      ///< function code not supported
  kIllegalDataAddress = 2,   ///< an address is not in the table, read-only, or splits a value
  kIllegalDataValue = 3,     ///< a value is out of range, or a bad quantity of registers
  kServerDeviceFailure = 4,  ///< the device cannot do it in its current state
  kServerDeviceBusy = 6,     ///< the device is busy with a previous command
};

/// Checks a read of `count` registers from `address` (function 3): every address in the table.
ExceptionCode check_read(RegisterTable table, std::uint16_t address, std::size_t count);
/// Checks a write (functions 6 and 16): each value written whole, writable and in range.
ExceptionCode check_write(RegisterTable table, std::uint16_t address,
                          std::span<const std::uint16_t> words);

/// The table as CSV: address,name,type,words,access,unit,scale,min,max,description.
std::string to_csv(RegisterTable table);
/// The table as a Markdown table (same columns).
std::string to_markdown_table(RegisterTable table);

}  // namespace flexcast::modbus
