#include "cellio/cellio.h"

#include <unistd.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iomanip>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "device_clock.h"
#include "dispenser/modbus_dispenser.h"
#include "emergency_stop.h"
#include "printer/marlin_host.h"
#include "serial/serial_ports.h"
#include "tilt/modbus_tilt_table.h"

namespace flexcast::drivers {
namespace {

// A usage error: message for stderr, exit 1.
struct UsageError {
  std::string message;
};

// `--name value` options, `--flag`s and positionals of one command line.
struct CommandLine {
  std::vector<std::string> positionals;
  std::map<std::string, std::string> values;
  std::set<std::string> flags;

  bool has(const std::string& name) const { return values.count(name) > 0; }
  std::string get(const std::string& name, const std::string& fallback = "") const {
    auto it = values.find(name);
    return it == values.end() ? fallback : it->second;
  }
  double number(const std::string& name, double fallback) const {
    if (!has(name)) return fallback;
    return parse_number(name, get(name));
  }
  static double parse_number(const std::string& what, const std::string& text) {
    double value = 0;
    auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc() || ptr != text.data() + text.size() || !std::isfinite(value)) {
      throw UsageError{what + " needs a number, got '" + text + "'"};
    }
    return value;
  }
  static long parse_integer(const std::string& what, const std::string& text, long min, long max) {
    long value = 0;
    auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc() || ptr != text.data() + text.size() || value < min || value > max) {
      throw UsageError{what + " needs a whole number " + std::to_string(min) + ".." +
                       std::to_string(max) + ", got '" + text + "'"};
    }
    return value;
  }
  long integer(const std::string& name, long fallback, long min, long max) const {
    if (!has(name)) return fallback;
    return parse_integer(name, get(name), min, max);
  }
};

CommandLine parse(int argc, char** argv, int first, const std::set<std::string>& valued,
                  const std::set<std::string>& flags) {
  CommandLine line;
  for (int i = first; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.size() > 2 && arg.rfind("--", 0) == 0) {
      if (flags.count(arg)) {
        line.flags.insert(arg);
      } else if (valued.count(arg)) {
        if (i + 1 >= argc) throw UsageError{"option " + arg + " needs a value"};
        line.values[arg] = argv[++i];
      } else {
        throw UsageError{"unknown option " + arg};
      }
    } else {
      line.positionals.push_back(arg);
    }
  }
  return line;
}

// Endpoints written by `cellsim --state-dir DIR` (DIR/endpoints.json).
struct Endpoints {
  std::string printer_port;
  std::string dispenser;
  int dispenser_slave = 1;
  std::string tilt;
  int tilt_slave = 2;
};

Endpoints read_endpoints(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw UsageError{"cannot read endpoints file " + path};
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object())
    throw UsageError{path + " is not a cellsim endpoints.json"};
  Endpoints e;
  auto tcp = [](const nlohmann::json& device) {
    return "tcp:" + device["tcp"].value("host", std::string("127.0.0.1")) + ":" +
           std::to_string(device["tcp"].value("port", 502));
  };
  if (j.contains("printer"))
    e.printer_port = j["printer"].value("link", j["printer"].value("pty", std::string()));
  if (j.contains("dispenser")) {
    e.dispenser = tcp(j["dispenser"]);
    e.dispenser_slave = j["dispenser"].value("unit_id", 1);
  }
  if (j.contains("tilt")) {
    e.tilt = tcp(j["tilt"]);
    e.tilt_slave = j["tilt"].value("unit_id", 2);
  }
  return e;
}

int exit_code(std::error_code ec) {
  if (!ec) return kCellioOk;
  if (ec == make_error_code(DriverError::kBadArgument)) return kCellioUsage;
  if (ec == make_error_code(DriverError::kOpenFailed) ||
      ec == make_error_code(DriverError::kPortInUse) ||
      ec == make_error_code(DriverError::kNotConnected)) {
    return kCellioUnreachable;
  }
  if (ec == make_error_code(DriverError::kTimeout) ||
      ec == make_error_code(DriverError::kWrongDevice) ||
      ec == make_error_code(DriverError::kLinkLost)) {
    return kCellioNoAnswer;
  }
  return kCellioDeviceFailed;
}

// Runs `io` until `done` is true (timers of polling devices keep it busy forever otherwise).
void run_until(boost::asio::io_context& io, const bool& done) {
  while (!done) {
    io.run_one_for(std::chrono::milliseconds(100));
    if (io.stopped()) io.restart();
  }
}

std::string format_duration(double s) {
  const long total = std::lround(std::max(0.0, s));
  std::ostringstream text;
  if (total >= 3600) text << total / 3600 << "h ";
  if (total >= 60) text << (total % 3600) / 60 << "m ";
  text << total % 60 << "s";
  return text.str();
}

std::string hex4(int value) {
  char buffer[8];
  std::snprintf(buffer, sizeof buffer, "%04x", value & 0xFFFF);
  return buffer;
}

int fail(std::ostream& err, std::error_code ec, const std::string& what) {
  err << "cellio: " << what << ": " << ec.message() << "\n";
  return exit_code(ec);
}

// ---------------------------------------------------------------- ports

int cmd_ports(const CommandLine& line, std::ostream& out) {
  const auto ports = list_serial_ports();
  if (line.flags.count("--json")) {
    nlohmann::json list = nlohmann::json::array();
    for (const SerialPortInfo& p : ports) {
      nlohmann::json item = {
          {"path", p.path}, {"description", p.description}, {"transport", p.transport}};
      if (p.usb_vid >= 0) {
        item["usb_vid"] = hex4(p.usb_vid);
        item["usb_pid"] = hex4(p.usb_pid);
        item["serial"] = p.usb_serial;
        item["manufacturer"] = p.manufacturer;
        item["product"] = p.product;
      }
      list.push_back(item);
    }
    out << list.dump(2) << "\n";
    return kCellioOk;
  }
  if (ports.empty()) {
    out << "no serial ports found (pseudo-terminals such as cellsim's are not listed)\n";
    return kCellioOk;
  }
  for (const SerialPortInfo& p : ports) {
    out << p.path;
    if (p.usb_vid >= 0) {
      out << "  usb:" << hex4(p.usb_vid) << ":" << hex4(p.usb_pid);
      if (!p.usb_serial.empty()) out << ":" << p.usb_serial;
      if (!p.manufacturer.empty() || !p.product.empty())
        out << "  " << p.manufacturer << " " << p.product;
    } else {
      out << "  " << p.transport;
    }
    if (!p.description.empty()) out << "  (" << p.description << ")";
    out << "\n";
  }
  return kCellioOk;
}

// ---------------------------------------------------------------- printer

// The devices' clock: with --endpoints, device time at cellsim's time scale (a console run is
// one command, so one clock for the process).
const DeviceClock* cell_clock(const CommandLine& line) {
  static std::optional<DeviceClock> clock;
  if (!clock) {
    double scale = 1;
    if (line.has("--endpoints")) {
      const TimeScaleRead read = read_time_scale(line.get("--endpoints"));
      if (!read.error.empty()) throw UsageError{read.error};
      scale = read.time_scale;
    }
    clock.emplace(scale);
  }
  return &*clock;
}

MarlinHostOptions printer_options(const CommandLine& line, const std::string& port) {
  MarlinHostOptions options;
  options.clock = cell_clock(line);
  options.serial.port = port;
  options.serial.baud = static_cast<int>(line.integer("--baud", 115200, 300, 4000000));
  options.window_lines = static_cast<std::size_t>(line.integer("--window", 1, 1, 4));
  options.response_timeout_s = line.number("--timeout-s", options.response_timeout_s);
  options.start_wait_s = line.number("--start-wait-s", options.start_wait_s);
  if (!(options.response_timeout_s > 0) || options.start_wait_s < 0)
    throw UsageError{"timeouts must be positive"};
  return options;
}

std::string printer_port(const CommandLine& line) {
  if (line.has("--port")) return line.get("--port");
  if (line.has("--endpoints")) {
    const std::string port = read_endpoints(line.get("--endpoints")).printer_port;
    if (!port.empty()) return port;
  }
  throw UsageError{"--port P (or --endpoints FILE) is required"};
}

int activate_printer(boost::asio::io_context& io, MarlinHost& host, std::ostream& err) {
  bool done = false;
  std::error_code result;
  host.activate([&](std::error_code ec) {
    result = ec;
    done = true;
  });
  run_until(io, done);
  if (result) {
    err << "cellio: printer: " << host.read().last_error << "\n";
    return exit_code(result);
  }
  return kCellioOk;
}

int cmd_printer(const CommandLine& line, std::ostream& out, std::ostream& err) {
  if (line.positionals.empty()) throw UsageError{"printer needs stream FILE or send COMMAND..."};
  const std::string& action = line.positionals[0];
  if (action != "stream" && action != "send")
    throw UsageError{"unknown printer command '" + action + "'"};
  if (action == "stream" && line.positionals.size() != 2)
    throw UsageError{"printer stream needs one FILE"};
  if (action == "send" && line.positionals.size() < 2)
    throw UsageError{"printer send needs a COMMAND"};
  GcodeJob job;
  if (action == "stream") {
    GcodeLoadResult loaded = load_gcode_file(line.positionals[1]);
    if (!loaded.error.empty()) {
      err << "cellio: " << loaded.error << "\n";
      return kCellioUsage;
    }
    job = std::move(loaded.job);
  }
  boost::asio::io_context io;
  MarlinHost host(io, printer_options(line, printer_port(line)));
  if (host.configure() != ReturnType::kOk) throw UsageError{host.read().last_error};
  if (const int code = activate_printer(io, host, err); code != kCellioOk) return code;
  // Once connected, what the printer does on its own is reported as it happens.
  host.set_event_handler([&](const DeviceEvent& e) {
    if (e.kind == EventKind::kPrinterReset || e.kind == EventKind::kThermalRunaway ||
        e.kind == EventKind::kFirmwareError || e.kind == EventKind::kHalted ||
        e.kind == EventKind::kLinkLost) {
      err << "\ncellio: printer: " << to_string(e.kind) << ": " << e.message << "\n";
    }
  });

  if (action == "send") {
    for (std::size_t i = 1; i < line.positionals.size(); ++i) {
      bool done = false;
      std::error_code result;
      std::vector<std::string> reply;
      if (host.send(line.positionals[i],
                    [&](std::error_code ec, const std::vector<std::string>& lines) {
                      result = ec;
                      reply = lines;
                      done = true;
                    }) != ReturnType::kOk) {
        throw UsageError{"'" + line.positionals[i] + "' is not a command Marlin can take"};
      }
      run_until(io, done);
      if (result) return fail(err, result, "printer: " + line.positionals[i]);
      for (const std::string& r : reply) out << r << "\n";
    }
    return kCellioOk;
  }

  const bool bar = isatty(STDERR_FILENO);
  int last_decile = -1;
  host.set_progress_handler([&](const JobProgress& p) {
    if (bar) {
      const int filled = static_cast<int>(p.percent / 100.0 * 30);
      err << "\r[" << std::string(filled, '#') << std::string(30 - filled, '.') << "] "
          << std::fixed << std::setprecision(1) << std::setw(5) << p.percent << "%  "
          << p.lines_done << "/" << p.lines_total << " lines";
      if (p.time_left_s) err << "  " << format_duration(*p.time_left_s) << " left   ";
      err.flush();
    } else if (static_cast<int>(p.percent / 10) != last_decile) {
      last_decile = static_cast<int>(p.percent / 10);
      err << "cellio: " << std::fixed << std::setprecision(0) << p.percent << "% (" << p.lines_done
          << "/" << p.lines_total << " lines)\n";
    }
  });
  bool done = false;
  std::error_code result;
  JobSummary summary;
  host.stream(std::move(job), [&](std::error_code ec, const JobSummary& s) {
    result = ec;
    summary = s;
    done = true;
  });
  boost::asio::signal_set signals(io, SIGINT, SIGTERM);
  signals.async_wait([&](boost::system::error_code ec, int) {
    if (!ec) host.abort();
  });
  run_until(io, done);
  signals.cancel();
  if (bar) err << "\n";
  const LinkCounters& c = summary.link;
  const double rate = summary.duration_s > 0 ? summary.progress.lines_done / summary.duration_s : 0;
  out << "streamed " << summary.progress.lines_done << "/" << summary.progress.lines_total
      << " lines in " << std::fixed << std::setprecision(1) << summary.duration_s << " s ("
      << std::setprecision(0) << rate << " lines/s); resend requests " << c.resend_requests
      << " (lines resent " << c.lines_resent << ", duplicates ignored " << c.resends_ignored
      << "), timeouts " << c.timeouts << " (lost oks " << c.lost_oks << "), busy " << c.busy_seen
      << "\n";
  if (result) return fail(err, result, "printer: job stopped");
  return kCellioOk;
}

// ---------------------------------------------------------------- Modbus devices

ModbusEndpoint modbus_endpoint(const std::string& text) {
  const ModbusEndpointParse parsed = parse_modbus_endpoint(text);
  if (!parsed.error.empty()) throw UsageError{parsed.error};
  return parsed.endpoint;
}

ModbusBusOptions bus_options(const CommandLine& line, const std::string& endpoint) {
  ModbusBusOptions options;
  options.endpoint = modbus_endpoint(endpoint);
  options.response_timeout_s = line.number("--timeout-s", 0.5);
  options.retries = static_cast<int>(line.integer("--retries", 2, 0, 10));
  if (!(options.response_timeout_s > 0)) throw UsageError{"--timeout-s must be positive"};
  return options;
}

// Endpoint and slave id of `device` ("dispenser" or "tilt") from --modbus/--slave or --endpoints.
std::pair<std::string, int> modbus_target(const CommandLine& line, const std::string& device) {
  std::string endpoint = line.get("--modbus");
  int slave = device == "dispenser" ? 1 : 2;
  if (line.has("--endpoints")) {
    const Endpoints e = read_endpoints(line.get("--endpoints"));
    if (endpoint.empty()) endpoint = device == "dispenser" ? e.dispenser : e.tilt;
    slave = device == "dispenser" ? e.dispenser_slave : e.tilt_slave;
  }
  if (endpoint.empty())
    throw UsageError{device + " needs --modbus rtu:PORT[:BAUD[:8E1]]|tcp:HOST:PORT"};
  slave = static_cast<int>(line.integer("--slave", slave, 1, 247));
  return {endpoint, slave};
}

std::error_code wait_for(boost::asio::io_context& io,
                         const std::function<void(CompletionHandler)>& start) {
  bool done = false;
  std::error_code result;
  start([&](std::error_code ec) {
    result = ec;
    done = true;
  });
  run_until(io, done);
  return result;
}

std::string describe_activation(std::error_code ec, const std::string& device, const ModbusBus& bus,
                                int slave) {
  const std::string where =
      device + " (slave " + std::to_string(slave) + " on " + bus.endpoint().to_string() + ")";
  if (ec == make_error_code(DriverError::kNotConnected)) return "cannot connect to " + where;
  if (ec == make_error_code(DriverError::kTimeout)) return where + " does not answer";
  if (ec == make_error_code(DriverError::kWrongDevice))
    return where + " is not a FlexCast " + device;
  return where;
}

void print_status(std::ostream& out, const DispenserStatus& s) {
  out << std::fixed << std::setprecision(3) << "state: " << to_string(s.state) << "\n"
      << "alarms: ";
  if (s.alarms.empty()) out << "none";
  for (std::size_t i = 0; i < s.alarms.size(); ++i) out << (i ? ", " : "") << s.alarms[i];
  out << "\nwarnings: ";
  if (s.warnings.empty()) out << "none";
  for (std::size_t i = 0; i < s.warnings.size(); ++i) out << (i ? ", " : "") << s.warnings[i];
  out << "\nlast_shot_id: " << s.last_shot_id << "\nshot_counter: " << s.shot_counter
      << "\nreservoir_a_ml: " << s.reservoir_a_ml << "\nreservoir_b_ml: " << s.reservoir_b_ml
      << "\nreservoir_capacity_ml: " << s.reservoir_capacity_ml << "\ntotal_a_ml: " << s.total_a_ml << "\ntotal_b_ml: " << s.total_b_ml
      << "\npressure_bar: " << std::setprecision(2) << s.pressure_bar
      << "\nshot_dispensed_ml: " << std::setprecision(3) << s.shot_dispensed_ml << "\n";
}

void print_status(std::ostream& out, const TiltStatus& s) {
  out << std::fixed << std::setprecision(2) << "state: " << to_string(s.state)
      << "\nhomed: " << (s.homed ? "yes" : "no") << "\nangle_deg: " << s.angle_deg
      << "\nvelocity_deg_per_s: " << s.velocity_deg_per_s << "\nfault_code: " << s.fault_code
      << "\nmove_counter: " << s.move_counter << "\nrock_cycles_done: " << s.rock_cycles_done
      << "\n";
}

int cmd_dispenser(const CommandLine& line, std::ostream& out, std::ostream& err) {
  if (line.positionals.empty())
    throw UsageError{"dispenser needs one of status|shot|prime|purge|refill|clear|stop"};
  const std::string action = line.positionals[0];
  static const std::set<std::string> kActions = {"status", "shot",  "prime", "purge",
                                                 "refill", "clear", "stop"};
  if (!kActions.count(action)) throw UsageError{"unknown dispenser command '" + action + "'"};
  if (line.positionals.size() != (action == "refill" ? 2u : 1u))
    throw UsageError{action == "refill" ? "dispenser refill needs A or B"
                                        : "dispenser " + action + " takes no argument"};
  if ((action == "shot" || action == "refill") && !line.has("--volume-ml"))
    throw UsageError{"dispenser " + action + " needs --volume-ml V"};
  if (action == "refill" && line.positionals[1] != "A" && line.positionals[1] != "B")
    throw UsageError{"dispenser refill needs A or B, got '" + line.positionals[1] + "'"};
  const auto [endpoint, slave] = modbus_target(line, "dispenser");
  boost::asio::io_context io;
  ModbusBus bus(io, bus_options(line, endpoint));
  bus.start();
  ModbusDispenserOptions options;
  options.clock = cell_clock(line);
  options.slave_id = slave;
  options.watchdog_ms = 0;  // a console leaves the device without a host afterwards
  ModbusDispenser dispenser(io, bus, options);
  dispenser.set_event_handler([&](const DeviceEvent& e) {
    if (e.kind == EventKind::kAlarm) err << "cellio: " << e.message << "\n";
  });
  if (action == "stop") {
    const std::error_code ec = wait_for(io, [&](CompletionHandler h) { dispenser.stop(h); });
    if (ec) return fail(err, ec, describe_activation(ec, "dispenser", bus, slave));
    out << "dispenser stopped\n";
    return kCellioOk;
  }
  if (const std::error_code ec =
          wait_for(io, [&](CompletionHandler h) { dispenser.activate(h); })) {
    return fail(err, ec, describe_activation(ec, "dispenser", bus, slave));
  }
  std::error_code result;
  if (action == "status") {
    print_status(out, dispenser.read());
  } else if (action == "shot") {
    ShotRequest shot;
    shot.volume_ml = line.number("--volume-ml", 0);
    shot.flow_ml_per_s = line.number("--flow-ml-s", 10);
    if (line.has("--ratio")) {
      const std::string ratio = line.get("--ratio");
      const auto colon = ratio.find(':');
      if (colon == std::string::npos) throw UsageError{"--ratio needs A:B, e.g. 1:1 or 100:45"};
      shot.ratio_a = CommandLine::parse_number("--ratio", ratio.substr(0, colon));
      shot.ratio_b = CommandLine::parse_number("--ratio", ratio.substr(colon + 1));
    }
    shot.shot_id = static_cast<std::uint32_t>(line.integer(
        "--shot-id", static_cast<long>(dispenser.read().last_shot_id) + 1, 1, 4294967295L));
    bool done = false;
    ShotResult r;
    dispenser.shot(shot, [&](std::error_code ec, const ShotResult& res) {
      result = ec;
      r = res;
      done = true;
    });
    run_until(io, done);
    if (result && !r.message.empty()) err << "cellio: " << r.message << "\n";
    if (result == make_error_code(DriverError::kBadArgument)) {
      throw UsageError{
          "shot rejected: volume 0.1..2000 mL, flow 0.1..50 mL/s, ratio parts 0.01..100, "
          "and --shot-id above the last executed id " +
          std::to_string(dispenser.read().last_shot_id)};
    }
    if (r.already_executed) {
      out << "shot " << r.shot_id << " was already executed; nothing poured\n";
    } else {
      out << "shot " << r.shot_id << ": " << std::fixed << std::setprecision(3) << r.dispensed_ml
          << " mL"
          << " (start attempts " << r.start_attempts << ", read-backs " << r.readbacks << ")\n";
    }
  } else if (action == "prime" || action == "purge") {
    const double volume = line.number("--volume-ml", action == "prime" ? 5 : 10);
    result = wait_for(io, [&](CompletionHandler h) {
      action == "prime" ? dispenser.prime(volume, h) : dispenser.purge(volume, h);
    });
    if (result == make_error_code(DriverError::kBadArgument))
      throw UsageError{"--volume-ml must be 0..200"};
    if (!result) out << action << " of " << volume << " mL done\n";
  } else if (action == "refill") {
    const ResinPart part = line.positionals[1] == "A" ? ResinPart::kA : ResinPart::kB;
    const double volume = line.number("--volume-ml", 0);
    if (!(volume > 0)) throw UsageError{"--volume-ml must be above 0"};
    const DispenserStatus before = dispenser.read();
    result = wait_for(io, [&](CompletionHandler h) { dispenser.refill(part, volume, h); });
    const DispenserStatus& after = dispenser.read();
    const double level = part == ResinPart::kA ? after.reservoir_a_ml : after.reservoir_b_ml;
    if (result == make_error_code(DriverError::kBadArgument)) {
      err << "cellio: refill " << line.positionals[1] << " by " << volume
          << " mL refused: the reservoir holds " << std::fixed << std::setprecision(1)
          << (part == ResinPart::kA ? before.reservoir_a_ml : before.reservoir_b_ml) << " of "
          << after.reservoir_capacity_ml << " mL\n";
      return kCellioDeviceFailed;
    }
    if (!result)
      out << "reservoir " << line.positionals[1] << ": " << std::fixed << std::setprecision(1)
          << level << " of " << after.reservoir_capacity_ml << " mL\n";
  } else if (action == "clear") {
    result = wait_for(io, [&](CompletionHandler h) { dispenser.clear_alarms(h); });
    if (!result) out << "alarms cleared\n";
    if (result == make_error_code(DriverError::kDeviceAlarm)) {
      err << "cellio: alarm cause still present: ";
      for (const std::string& a : dispenser.read().alarms) err << a << "; ";
      err << "\n";
    }
  }
  if (result) return fail(err, result, "dispenser " + action);
  return kCellioOk;
}

int cmd_tilt(const CommandLine& line, std::ostream& out, std::ostream& err) {
  if (line.positionals.empty())
    throw UsageError{"tilt needs one of status|home|move DEG|rock AMP PERIOD CYCLES|stop|clear"};
  const std::string action = line.positionals[0];
  const std::map<std::string, std::size_t> kArity = {{"status", 1}, {"home", 1}, {"move", 2},
                                                     {"rock", 4},   {"stop", 1}, {"clear", 1}};
  const auto arity = kArity.find(action);
  if (arity == kArity.end()) throw UsageError{"unknown tilt command '" + action + "'"};
  if (line.positionals.size() != arity->second) {
    throw UsageError{"tilt " + action + " takes " + std::to_string(arity->second - 1) +
                     " argument(s)"};
  }
  // Arguments are checked before anything is connected.
  double angle = 0;
  RockProgram program;
  if (action == "move") angle = CommandLine::parse_number("move DEG", line.positionals[1]);
  if (action == "rock") {
    program.amplitude_deg = CommandLine::parse_number("rock AMP_DEG", line.positionals[1]);
    program.period_s = CommandLine::parse_number("rock PERIOD_S", line.positionals[2]);
    program.cycles =
        static_cast<int>(CommandLine::parse_integer("rock CYCLES", line.positionals[3], 1, 10000));
  }
  const auto [endpoint, slave] = modbus_target(line, "tilt");
  boost::asio::io_context io;
  ModbusBus bus(io, bus_options(line, endpoint));
  bus.start();
  ModbusTiltTableOptions options;
  options.clock = cell_clock(line);
  options.slave_id = slave;
  options.speed_deg_per_s = line.number("--speed-deg-s", options.speed_deg_per_s);
  ModbusTiltTable tilt(io, bus, options);
  if (tilt.configure() != ReturnType::kOk) throw UsageError{"--speed-deg-s must be 0.1..90"};
  tilt.set_event_handler([&](const DeviceEvent& e) {
    if (e.kind == EventKind::kFault) err << "cellio: " << e.message << "\n";
  });
  if (action == "stop") {
    const std::error_code ec = wait_for(io, [&](CompletionHandler h) { tilt.stop(h); });
    if (ec) return fail(err, ec, describe_activation(ec, "tilt table", bus, slave));
    out << "tilt table stopped\n";
    return kCellioOk;
  }
  if (const std::error_code ec = wait_for(io, [&](CompletionHandler h) { tilt.activate(h); })) {
    return fail(err, ec, describe_activation(ec, "tilt table", bus, slave));
  }
  std::error_code result;
  if (action == "home") {
    result = wait_for(io, [&](CompletionHandler h) { tilt.home(h); });
  } else if (action == "move") {
    result = wait_for(io, [&](CompletionHandler h) { tilt.move_to(angle, h); });
    if (result == make_error_code(DriverError::kBadArgument))
      throw UsageError{"move DEG must be -45..45"};
  } else if (action == "rock") {
    result = wait_for(io, [&](CompletionHandler h) { tilt.rock(program, h); });
    if (result == make_error_code(DriverError::kBadArgument)) {
      throw UsageError{
          "rock needs AMP_DEG 0..30 (within ±45° of the current angle), PERIOD_S 0.2..60, "
          "and a peak speed AMP×2π/PERIOD of at most 90°/s"};
    }
  } else if (action == "clear") {
    result = wait_for(io, [&](CompletionHandler h) { tilt.clear(h); });
  }
  if (result == make_error_code(DriverError::kRejected)) {
    err << "cellio: tilt " << action << ": refused in state " << to_string(tilt.read().state)
        << (tilt.read().homed ? "" : " (not homed: run `cellio tilt ... home` first)") << "\n";
    return kCellioDeviceFailed;
  }
  if (result) return fail(err, result, "tilt " + action);
  print_status(out, tilt.read());
  return kCellioOk;
}

// ---------------------------------------------------------------- estop

int cmd_estop(const CommandLine& line, std::ostream& out, std::ostream& err) {
  if (!line.positionals.empty()) throw UsageError{"estop takes no arguments besides options"};
  std::optional<Endpoints> endpoints;
  if (line.has("--endpoints")) endpoints = read_endpoints(line.get("--endpoints"));
  std::string port = line.get("--port", endpoints ? endpoints->printer_port : "");
  std::string dispenser_ep = line.get("--dispenser", endpoints ? endpoints->dispenser : "");
  std::string tilt_ep = line.get("--tilt", endpoints ? endpoints->tilt : "");
  const int dispenser_slave = static_cast<int>(
      line.integer("--dispenser-slave", endpoints ? endpoints->dispenser_slave : 1, 1, 247));
  const int tilt_slave =
      static_cast<int>(line.integer("--tilt-slave", endpoints ? endpoints->tilt_slave : 2, 1, 247));
  if (port.empty() && dispenser_ep.empty() && tilt_ep.empty()) {
    throw UsageError{"estop needs --port P, --dispenser EP, --tilt EP or --endpoints FILE"};
  }
  boost::asio::io_context io;
  std::unique_ptr<MarlinHost> printer;
  std::unique_ptr<ModbusBus> dispenser_bus, tilt_bus;
  std::unique_ptr<ModbusDispenser> dispenser;
  std::unique_ptr<ModbusTiltTable> tilt;
  EmergencyStopTargets targets;
  int code = kCellioOk;
  if (!port.empty()) {
    MarlinHostOptions options = printer_options(line, port);
    printer = std::make_unique<MarlinHost>(io, options);
    // M112 goes to Marlin's emergency parser: no line-number sync needed, only an open port.
    printer->activate([](std::error_code) {});
    if (printer->read().state == PrinterState::kInactive) {
      err << "cellio: estop: printer: " << printer->read().last_error << "\n";
      code = kCellioUnreachable;
      printer.reset();
    } else {
      targets.printer = printer.get();
    }
  }
  if (!dispenser_ep.empty()) {
    dispenser_bus = std::make_unique<ModbusBus>(io, bus_options(line, dispenser_ep));
    dispenser_bus->start();
    ModbusDispenserOptions options;
    options.slave_id = dispenser_slave;
    dispenser = std::make_unique<ModbusDispenser>(io, *dispenser_bus, options);
    targets.dispenser = dispenser.get();
  }
  if (!tilt_ep.empty()) {
    // One RTU line carries both devices: one bus for both, as on real RS-485.
    const bool shared = dispenser_bus && tilt_ep == dispenser_ep;
    if (!shared) {
      tilt_bus = std::make_unique<ModbusBus>(io, bus_options(line, tilt_ep));
      tilt_bus->start();
    }
    ModbusTiltTableOptions options;
    options.slave_id = tilt_slave;
    tilt = std::make_unique<ModbusTiltTable>(io, shared ? *dispenser_bus : *tilt_bus, options);
    targets.tilt = tilt.get();
  }
  bool done = false;
  EmergencyStopReport report;
  emergency_stop_all(targets, [&](const EmergencyStopReport& r) {
    report = r;
    done = true;
  });
  run_until(io, done);
  auto leg = [&](const char* name, const EmergencyStopLeg& l) {
    if (!l.attempted) return;
    if (l.error) {
      err << "cellio: estop: " << name << ": " << l.error.message() << "\n";
      code = std::max(code, exit_code(l.error));
    } else {
      out << name << ": stopped in " << std::fixed << std::setprecision(1) << l.latency_ms
          << " ms\n";
    }
  };
  leg("printer", report.printer);
  leg("dispenser", report.dispenser);
  leg("tilt", report.tilt);
  return code;
}

}  // namespace

void cellio_usage(std::ostream& out) {
  out << "usage: cellio ports [--json]\n"
         "       cellio printer --port P [--baud B] [--window N] [--timeout-s S] [--start-wait-s "
         "S] stream FILE\n"
         "       cellio printer --port P [--baud B] send 'M105' ['G28' ...]\n"
         "       cellio dispenser --modbus EP [--slave N] status|clear|stop\n"
         "       cellio dispenser --modbus EP [--slave N] shot --volume-ml V [--shot-id K] "
         "[--ratio A:B] [--flow-ml-s F]\n"
         "       cellio dispenser --modbus EP [--slave N] prime|purge [--volume-ml V]\n"
         "       cellio dispenser --modbus EP [--slave N] refill A|B --volume-ml V\n"
         "       cellio tilt --modbus EP [--slave N] status|home|move DEG|rock AMP_DEG PERIOD_S "
         "CYCLES|stop|clear\n"
         "       cellio estop [--port P] [--dispenser EP [--dispenser-slave N]] [--tilt EP "
         "[--tilt-slave N]]\n"
         "  P   serial device path (/dev/ttyACM0, a pty) or usb:VID:PID[:SERIAL] (see `cellio "
         "ports`)\n"
         "  EP  rtu:PORT[:BAUD[:8E1]] (default 19200 8E1) or tcp:HOST:PORT\n"
         "  --endpoints FILE  take ports, endpoints and slave ids from cellsim's endpoints.json\n"
         "  --timeout-s S     printer: silence before an M105 poke (default 4); Modbus: reply "
         "timeout (0.5)\n"
         "  --retries N       Modbus retries of idempotent requests after a timeout (default 2)\n"
         "exit: 0 ok, 1 usage error, 2 port or endpoint cannot be opened, 3 device does not "
         "answer\n"
         "      or is not the expected device, 4 device refused or failed (alarm, fault, halt, "
         "reset)\n";
}

int run_cellio(int argc, char** argv, std::ostream& out, std::ostream& err) {
  try {
    if (argc < 2) throw UsageError{"missing command"};
    const std::string command = argv[1];
    if (command == "--help" || command == "-h" || command == "help") {
      cellio_usage(out);
      return kCellioOk;
    }
    const std::set<std::string> common = {"--endpoints", "--timeout-s", "--retries"};
    auto with = [&](std::set<std::string> extra) {
      extra.insert(common.begin(), common.end());
      return extra;
    };
    if (command == "ports") return cmd_ports(parse(argc, argv, 2, {}, {"--json"}), out);
    if (command == "printer") {
      return cmd_printer(
          parse(argc, argv, 2, with({"--port", "--baud", "--window", "--start-wait-s"}), {}), out,
          err);
    }
    if (command == "dispenser") {
      return cmd_dispenser(
          parse(argc, argv, 2,
                with({"--modbus", "--slave", "--volume-ml", "--shot-id", "--ratio", "--flow-ml-s"}),
                {}),
          out, err);
    }
    if (command == "tilt")
      return cmd_tilt(parse(argc, argv, 2, with({"--modbus", "--slave", "--speed-deg-s"}), {}), out,
                      err);
    if (command == "estop") {
      return cmd_estop(parse(argc, argv, 2,
                             with({"--port", "--baud", "--dispenser", "--dispenser-slave", "--tilt",
                                   "--tilt-slave", "--window", "--start-wait-s"}),
                             {}),
                       out, err);
    }
    throw UsageError{"unknown command '" + command + "'"};
  } catch (const UsageError& e) {
    err << "cellio: " << e.message << " (cellio --help for usage)\n";
    return kCellioUsage;
  }
}

}  // namespace flexcast::drivers
