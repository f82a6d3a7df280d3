#include "sim/modbus/modbus_device.h"

namespace flexcast::sim {

modbus::ExceptionCode ModbusDevice::read_registers(std::uint16_t address, std::uint16_t count,
                                                   std::uint16_t* out, const SimTime& now) {
  advance(now);
  on_request(now);
  const modbus::ExceptionCode check = modbus::check_read(table(), address, count);
  if (check != modbus::ExceptionCode::kNone) return check;
  for (std::uint16_t i = 0; i < count; ++i) {
    const auto at = modbus::register_at(table(), static_cast<std::uint16_t>(address + i));
    std::uint16_t words[2] = {0, 0};
    if (at->spec->access != modbus::Access::kWrite) {
      modbus::encode(at->spec->type, read_value(*at->spec), words);
    }
    out[i] = words[at->word];
  }
  return modbus::ExceptionCode::kNone;
}

modbus::ExceptionCode ModbusDevice::write_registers(std::uint16_t address,
                                                    std::span<const std::uint16_t> words,
                                                    const SimTime& now) {
  advance(now);
  on_request(now);
  const modbus::ExceptionCode check = modbus::check_write(table(), address, words);
  if (check != modbus::ExceptionCode::kNone) return check;
  std::size_t i = 0;
  while (i < words.size()) {
    const modbus::RegisterSpec* spec =
        modbus::find_register(table(), static_cast<std::uint16_t>(address + i));
    const modbus::ExceptionCode result =
        write_value(*spec, modbus::decode(spec->type, words.data() + i), now);
    if (result != modbus::ExceptionCode::kNone) return result;
    i += static_cast<std::size_t>(modbus::word_count(spec->type));
  }
  return modbus::ExceptionCode::kNone;
}

}  // namespace flexcast::sim
