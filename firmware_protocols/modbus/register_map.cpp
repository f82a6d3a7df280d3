#include "firmware_protocols/modbus/register_map.h"

#include <cmath>
#include <cstdio>

namespace flexcast::modbus {
namespace {

std::string_view type_name(RegisterType type) {
  switch (type) {
    case RegisterType::kU16:
      return "u16";
    case RegisterType::kI16:
      return "i16";
    case RegisterType::kU32:
      return "u32";
    case RegisterType::kI32:
      return "i32";
  }
  return "?";
}

std::string_view access_name(Access access) {
  switch (access) {
    case Access::kRead:
      return "R";
    case Access::kReadWrite:
      return "RW";
    case Access::kWrite:
      return "W";
  }
  return "?";
}

std::string format_scale(double scale) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", scale);
  return buffer;
}

// CSV field: quoted when it holds a comma or a quote.
std::string csv_field(std::string_view text) {
  if (text.find_first_of(",\"") == std::string_view::npos) return std::string(text);
  std::string quoted = "\"";
  for (char c : text) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + "\"";
}

}  // namespace

const RegisterSpec* find_register(RegisterTable table, std::uint16_t address) {
  for (const RegisterSpec& spec : table) {
    if (spec.address == address) return &spec;
  }
  return nullptr;
}

const RegisterSpec* find_register(RegisterTable table, std::string_view name) {
  for (const RegisterSpec& spec : table) {
    if (spec.name == name) return &spec;
  }
  return nullptr;
}

std::optional<RegisterWord> register_at(RegisterTable table, std::uint16_t address) {
  for (const RegisterSpec& spec : table) {
    const int offset = static_cast<int>(address) - static_cast<int>(spec.address);
    if (offset >= 0 && offset < word_count(spec.type)) return RegisterWord{&spec, offset};
  }
  return std::nullopt;
}

void encode(RegisterType type, std::int64_t raw, std::uint16_t* words) {
  const auto bits = static_cast<std::uint32_t>(raw);
  if (word_count(type) == 2) {
    words[0] = static_cast<std::uint16_t>(bits >> 16);
    words[1] = static_cast<std::uint16_t>(bits & 0xFFFF);
  } else {
    words[0] = static_cast<std::uint16_t>(bits & 0xFFFF);
  }
}

std::int64_t decode(RegisterType type, const std::uint16_t* words) {
  switch (type) {
    case RegisterType::kU16:
      return words[0];
    case RegisterType::kI16:
      return static_cast<std::int16_t>(words[0]);
    case RegisterType::kU32:
      return (static_cast<std::uint32_t>(words[0]) << 16) | words[1];
    case RegisterType::kI32:
      return static_cast<std::int32_t>((static_cast<std::uint32_t>(words[0]) << 16) | words[1]);
  }
  return 0;
}

std::int64_t to_raw(const RegisterSpec& spec, double value) {
  return static_cast<std::int64_t>(std::llround(value / spec.scale));
}

double to_value(const RegisterSpec& spec, std::int64_t raw) {
  return static_cast<double>(raw) * spec.scale;
}

double unit_factor(std::string_view from, std::string_view to) {
  if (from == to) return 1;
  struct Conversion {
    std::string_view from, to;
    double factor;
  };
  static constexpr Conversion kConversions[] = {
      {"uL", "mL", 1e-3}, {"uL/s", "mL/s", 1e-3}, {"ms", "s", 1e-3}, {"uL", "L", 1e-6}};
  for (const Conversion& c : kConversions) {
    if (c.from == from && c.to == to) return c.factor;
    if (c.from == to && c.to == from) return 1 / c.factor;
  }
  return 0;
}

double value_in(const RegisterSpec& spec, std::int64_t raw, std::string_view unit) {
  const double factor = unit_factor(spec.unit, unit);
  return factor == 0 ? std::nan("") : to_value(spec, raw) * factor;
}

std::int64_t raw_from(const RegisterSpec& spec, double value, std::string_view unit) {
  const double factor = unit_factor(spec.unit, unit);
  return factor == 0 ? spec.max_raw + 1 : to_raw(spec, value / factor);
}

bool in_range(const RegisterSpec& spec, std::int64_t raw) {
  return raw >= spec.min_raw && raw <= spec.max_raw;
}

ExceptionCode check_read(RegisterTable table, std::uint16_t address, std::size_t count) {
  if (count < 1 || count > 125) return ExceptionCode::kIllegalDataValue;
  for (std::size_t i = 0; i < count; ++i) {
    if (address + i > 0xFFFF || !register_at(table, static_cast<std::uint16_t>(address + i))) {
      return ExceptionCode::kIllegalDataAddress;
    }
  }
  return ExceptionCode::kNone;
}

ExceptionCode check_write(RegisterTable table, std::uint16_t address,
                          std::span<const std::uint16_t> words) {
  if (words.empty() || words.size() > 123) return ExceptionCode::kIllegalDataValue;
  std::size_t i = 0;
  while (i < words.size()) {
    const std::size_t at = address + i;
    const RegisterSpec* spec =
        at > 0xFFFF ? nullptr : find_register(table, static_cast<std::uint16_t>(at));
    if (!spec || spec->access == Access::kRead) return ExceptionCode::kIllegalDataAddress;
    const std::size_t n = static_cast<std::size_t>(word_count(spec->type));
    if (i + n > words.size()) return ExceptionCode::kIllegalDataAddress;
    if (!in_range(*spec, decode(spec->type, words.data() + i))) {
      return ExceptionCode::kIllegalDataValue;
    }
    i += n;
  }
  return ExceptionCode::kNone;
}

std::string to_csv(RegisterTable table) {
  std::string csv = "address,name,type,words,access,unit,scale,min,max,description\n";
  for (const RegisterSpec& spec : table) {
    csv += std::to_string(spec.address) + "," + std::string(spec.name) + "," +
           std::string(type_name(spec.type)) + "," + std::to_string(word_count(spec.type)) + "," +
           std::string(access_name(spec.access)) + "," + csv_field(spec.unit) + "," +
           format_scale(spec.scale) + "," + std::to_string(spec.min_raw) + "," +
           std::to_string(spec.max_raw) + "," + csv_field(spec.description) + "\n";
  }
  return csv;
}

std::string to_markdown_table(RegisterTable table) {
  std::string md =
      "| address | name | type | words | access | unit | scale | min | max | description |\n"
      "|---:|---|---|---:|---|---|---:|---:|---:|---|\n";
  for (const RegisterSpec& spec : table) {
    md += "| " + std::to_string(spec.address) + " | `" + std::string(spec.name) + "` | " +
          std::string(type_name(spec.type)) + " | " + std::to_string(word_count(spec.type)) +
          " | " + std::string(access_name(spec.access)) + " | " + std::string(spec.unit) + " | " +
          format_scale(spec.scale) + " | " + std::to_string(spec.min_raw) + " | " +
          std::to_string(spec.max_raw) + " | " + std::string(spec.description) + " |\n";
  }
  return md;
}

}  // namespace flexcast::modbus
