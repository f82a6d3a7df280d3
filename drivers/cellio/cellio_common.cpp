#include "drivers/cellio/cellio_common.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <charconv>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "drivers/json_file.h"

namespace flexcast::drivers::cellio {
namespace {

// True when cellsim `pid` still holds DIR/cellsim.lock (or, with no lock file, is alive).
bool cellsim_running(const std::filesystem::path& dir, long pid) {
  const int fd = ::open((dir / "cellsim.lock").c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
  const bool locked = ::flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  ::close(fd);  // closing releases a shared lock we may have taken
  return locked;
}

std::string tcp_endpoint(const nlohmann::json& device) {
  const nlohmann::json tcp = device.value("tcp", nlohmann::json::object());
  return "tcp:" + tcp.value("host", std::string("127.0.0.1")) + ":" +
         std::to_string(tcp.value("port", 502));
}

}  // namespace

CellsimEndpoints read_cellsim_endpoints(const std::string& path) {
  const JsonFileRead read = read_json_file(path);
  if (!read.error.empty()) throw UsageError{"--endpoints: " + read.error};
  const nlohmann::json& j = read.json;
  if (!j.is_object() || !j.contains("printer") || !j.contains("dispenser"))
    throw UsageError{"--endpoints: " + path + " is not cellsim's endpoints.json"};
  try {
    if (j.contains("pid") && j["pid"].is_number_integer()) {
      const long pid = j["pid"].get<long>();
      const std::filesystem::path dir = std::filesystem::path(path).parent_path();
      if (!cellsim_running(dir.empty() ? "." : dir, pid)) {
        throw UnreachableError{"cellsim " + std::to_string(pid) + " is not running (" + path +
                               " is left from an earlier run; start cellsim --state-dir " +
                               (dir.empty() ? std::string(".") : dir.string()) + ")"};
      }
    }
    CellsimEndpoints e;
    e.printer_port = j["printer"].value("link", j["printer"].value("pty", std::string()));
    e.dispenser = tcp_endpoint(j["dispenser"]);
    e.dispenser_slave = j["dispenser"].value("unit_id", 1);
    if (j.contains("tilt")) {
      e.tilt = tcp_endpoint(j["tilt"]);
      e.tilt_slave = j["tilt"].value("unit_id", 2);
    }
    return e;
  } catch (const nlohmann::json::exception& error) {
    throw UsageError{"--endpoints: " + path + " has a field of the wrong type (" +
                     std::string(error.what()) + ")"};
  }
}

const DeviceClock* cell_clock(const CommonFlags& flags) {
  static std::optional<DeviceClock> clock;
  if (!clock) {
    double scale = 1;
    if (!flags.endpoints.empty()) {
      const TimeScaleRead read = read_time_scale(flags.endpoints);
      if (!read.error.empty()) throw UsageError{"--endpoints: " + read.error};
      scale = read.time_scale;
    }
    clock.emplace(scale);
  }
  return &*clock;
}

ModbusBusOptions bus_options(const CommonFlags& common, const std::string& endpoint) {
  const ModbusEndpointParse parsed = parse_modbus_endpoint(endpoint);
  if (!parsed.error.empty()) throw UsageError{parsed.error};
  ModbusBusOptions options;
  options.endpoint = parsed.endpoint;
  options.response_timeout_s = common.timeout_s.value_or(0.5);
  options.retries = common.retries;
  return options;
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

int fail(std::ostream& err, std::error_code ec, const std::string& what) {
  err << "cellio: " << what << ": " << ec.message() << "\n";
  return exit_code(ec);
}

void run_until(boost::asio::io_context& io, const bool& done) {
  while (!done) {
    io.run_one_for(std::chrono::milliseconds(100));
    if (io.stopped()) io.restart();
  }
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

std::pair<double, double> parse_ratio(const std::string& text) {
  auto part = [&](std::string_view s) {
    double value = 0;
    auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
    if (ec != std::errc() || ptr != s.data() + s.size() || !std::isfinite(value) || !(value > 0))
      throw UsageError{"--ratio needs A:B with two positive numbers, e.g. 1:1 or 100:45, got '" +
                       text + "'"};
    return value;
  };
  const auto colon = text.find(':');
  if (colon == std::string::npos)
    throw UsageError{"--ratio needs A:B, e.g. 1:1 or 100:45, got '" + text + "'"};
  const std::string_view view(text);
  return {part(view.substr(0, colon)), part(view.substr(colon + 1))};
}

}  // namespace flexcast::drivers::cellio
