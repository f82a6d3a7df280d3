#include "cell/config/cell_config.h"

#define TOML_HEADER_ONLY 1
#define TOML_EXCEPTIONS 0
#include <toml++/toml.h>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include "drivers/modbus/modbus_bus.h"

namespace flexcast::cell {
namespace {

// A bad key or value: the message already names the file, line and key.
struct ConfigError {
  std::string message;
};

std::string where(const std::string& source, const toml::source_region& region) {
  return source + ":" + std::to_string(region.begin.line);
}

// Reads the keys of one table; every key must be read by someone (finish() checks).
class Section {
 public:
  Section(const toml::table* table, std::string name, std::string source)
      : table_(table), name_(std::move(name)), source_(std::move(source)) {}

  void text(const char* key, std::string& out) {
    if (const toml::node* node = take(key)) {
      const auto value = node->value<std::string>();
      if (!value) fail(*node, key, "must be a string");
      out = *value;
    }
  }
  void number(const char* key, double& out, double min, double max) {
    if (const toml::node* node = take(key)) {
      const auto value = node->value<double>();
      if (!value || !std::isfinite(*value)) fail(*node, key, "must be a number");
      if (*value < min || *value > max) {
        std::ostringstream range;
        range << "must be between " << min << " and " << max << ", got " << *value;
        fail(*node, key, range.str());
      }
      out = *value;
    }
  }
  void integer(const char* key, int& out, int min, int max) {
    if (const toml::node* node = take(key)) {
      const auto value = node->value_exact<std::int64_t>();
      if (!value) fail(*node, key, "must be a whole number");
      if (*value < min || *value > max) {
        fail(*node, key,
             "must be between " + std::to_string(min) + " and " + std::to_string(max) + ", got " +
                 std::to_string(*value));
      }
      out = static_cast<int>(*value);
    }
  }
  void boolean(const char* key, bool& out) {
    if (const toml::node* node = take(key)) {
      const auto value = node->value_exact<bool>();
      if (!value) fail(*node, key, "must be true or false");
      out = *value;
    }
  }
  // Marks a key as read by someone else (a sub-table).
  void claim(const char* key) { read_.insert(key); }
  // Fails on the first key that no reader took.
  void finish() const {
    if (!table_) return;
    for (const auto& [key, node] : *table_) {
      if (!read_.count(std::string(key.str()))) {
        throw ConfigError{where(source_, key.source()) + ": " + qualified(std::string(key.str())) +
                          ": unknown key (see cell/examples/cell.toml)"};
      }
    }
  }

 private:
  const toml::node* take(const char* key) {
    read_.insert(key);
    return table_ ? table_->get(key) : nullptr;
  }
  [[noreturn]] void fail(const toml::node& node, const char* key, const std::string& what) const {
    throw ConfigError{where(source_, node.source()) + ": " + qualified(key) + ": " + what};
  }
  std::string qualified(const std::string& key) const {
    return name_.empty() ? key : name_ + "." + key;
  }

  const toml::table* table_;
  std::string name_;
  std::string source_;
  std::set<std::string> read_;
};

void read_printer(Section& s, PrinterConfig& c) {
  s.text("port", c.port);
  s.integer("baud", c.baud, 300, 4000000);
  s.number("response_timeout_s", c.response_timeout_s, 0.05, 600);
  s.number("start_wait_s", c.start_wait_s, 0, 60);
  s.boolean("ejector", c.ejector);
}

void read_modbus(Section& s, ModbusConfig& c) {
  s.text("line", c.line);
  s.number("response_timeout_s", c.response_timeout_s, 0.01, 10);
  s.integer("retries", c.retries, 0, 10);
  s.number("reconnect_interval_s", c.reconnect_interval_s, 0.01, 60);
}

void read_dispenser(Section& s, DispenserConfig& c) {
  s.integer("slave", c.slave, modbus::kMinUnitId, modbus::kMaxUnitId);
  s.text("line", c.line);
  s.number("purge_volume_ml", c.purge_volume_ml, 0, 1000);
  s.number("reserve_ml", c.reserve_ml, 0, 10000);
}

void read_tilt(Section& s, TiltConfig& c) {
  s.integer("slave", c.slave, modbus::kMinUnitId, modbus::kMaxUnitId);
  s.text("line", c.line);
  s.integer("tray_capacity", c.tray_capacity, 1, 64);
  s.number("max_amplitude_deg", c.max_amplitude_deg, 0.1, 45);
  s.number("min_period_s", c.min_period_s, 0.05, 600);
  s.integer("max_cycles", c.max_cycles, 1, 100000);
}

void read_molds(Section& s, MoldConfig& c) {
  s.integer("slots", c.slots, 1, 256);
  s.integer("wear_limit_casts", c.wear_limit_casts, 1, 100000);
}

void read_operator(Section& s, OperatorConfig& c) {
  s.number("prepare_s", c.prepare_s, 0, 86400);
  s.number("demold_s", c.demold_s, 0, 86400);
  s.number("mold_change_s", c.mold_change_s, 0, 86400);
  s.number("refill_s", c.refill_s, 0, 86400);
  s.number("bed_clear_s", c.bed_clear_s, 0, 86400);
}

const toml::table* subtable(const toml::table& root, const char* name, const std::string& source) {
  const toml::node* node = root.get(name);
  if (!node) return nullptr;
  if (!node->is_table()) {
    throw ConfigError{where(source, node->source()) + ": " + name + ": must be a table [" + name +
                      "]"};
  }
  return node->as_table();
}

CellConfig read_config(const toml::table& root, const std::string& source) {
  CellConfig config;
  using Reader = std::function<void(Section&)>;
  const std::vector<std::pair<const char*, Reader>> sections = {
      {"printer", [&](Section& s) { read_printer(s, config.printer); }},
      {"modbus", [&](Section& s) { read_modbus(s, config.modbus); }},
      {"dispenser", [&](Section& s) { read_dispenser(s, config.dispenser); }},
      {"tilt", [&](Section& s) { read_tilt(s, config.tilt); }},
      {"molds", [&](Section& s) { read_molds(s, config.molds); }},
      {"operator", [&](Section& s) { read_operator(s, config.operator_timing); }},
  };
  Section top(&root, "", source);
  top.text("state_dir", config.state_dir);
  top.text("journal", config.journal);
  top.text("listen", config.listen);
  top.text("token_file", config.token_file);
  top.number("time_scale", config.time_scale, 1e-3, 1e6);
  for (const auto& [name, reader] : sections) {
    top.claim(name);
    Section section(subtable(root, name, source), name, source);
    reader(section);
    section.finish();
  }
  top.finish();
  return config;
}

std::string check_host_port(const std::string& text) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0) return "must be HOST:PORT";
  const std::string port = text.substr(colon + 1);
  if (port.empty() || port.find_first_not_of("0123456789") != std::string::npos ||
      std::stol(port) > 65535) {
    return "must be HOST:PORT with a port 0..65535";
  }
  return "";
}

}  // namespace

std::string CellConfig::journal_path() const {
  return journal.empty() ? state_dir + "/journal.sqlite" : journal;
}

std::string CellConfig::token_path() const {
  return token_file.empty() ? state_dir + "/token" : token_file;
}

ConfigResult parse_cell_config(const std::string& text, const std::string& source,
                               bool require_devices) {
  ConfigResult result;
  toml::parse_result parsed = toml::parse(text, source);
  if (!parsed) {
    const toml::parse_error& e = parsed.error();
    result.error = where(source, e.source()) + ": " + std::string(e.description());
    return result;
  }
  try {
    result.config = read_config(parsed.table(), source);
  } catch (const ConfigError& e) {
    result.error = e.message;
    return result;
  }
  result.error = validate_cell_config(result.config, require_devices);
  if (!result.error.empty()) result.error = source + ": " + result.error;
  return result;
}

ConfigResult read_cell_config(const std::string& path, bool require_devices) {
  std::ifstream in(path);
  if (!in) return {{}, path + ": cannot read the configuration file"};
  std::stringstream text;
  text << in.rdbuf();
  return parse_cell_config(text.str(), path, require_devices);
}

std::string validate_cell_config(const CellConfig& config, bool require_devices) {
  if (config.state_dir.empty()) return "state_dir: must not be empty";
  if (const std::string e = check_host_port(config.listen); !e.empty()) return "listen: " + e;
  if (config.tilt.tray_capacity > config.molds.slots)
    return "tilt.tray_capacity: larger than molds.slots";
  if (!require_devices) return "";
  if (config.printer.port.empty()) return "printer.port: required (a device path or usb:VID:PID)";
  const std::pair<const char*, std::string> lines[] = {{"dispenser", config.dispenser_line()},
                                                       {"tilt", config.tilt_line()}};
  for (const auto& [device, line] : lines) {
    if (line.empty()) return std::string("modbus.line: required (or ") + device + ".line)";
    const drivers::ModbusEndpointParse parsed = drivers::parse_modbus_endpoint(line);
    if (!parsed.error.empty()) return std::string(device) + " Modbus line: " + parsed.error;
  }
  if (config.dispenser_line() == config.tilt_line() && config.dispenser.slave == config.tilt.slave)
    return "tilt.slave: must differ from dispenser.slave on a shared line";
  return "";
}

}  // namespace flexcast::cell
