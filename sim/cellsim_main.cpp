// cellsim: the simulated workcell (printer on a pty, dispenser and tilt table on Modbus TCP).
// Usage and exit codes: `cellsim --help` and sim/README.md.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>

#include "firmware_protocols/modbus/register_map.h"
#include "flexcast_version.h"
#include "sim/fault_spec.h"
#include "sim/modbus/modbus_rtu_server.h"
#include "sim/modbus/modbus_tcp_server.h"
#include "sim/modbus/resin_dispenser.h"
#include "sim/modbus/tilt_table.h"
#include "sim/printer/printer_port.h"
#include "sim/sim_clock.h"

namespace {

using namespace flexcast::sim;

constexpr int kExitOk = 0;        // stopped by SIGINT or SIGTERM
constexpr int kExitUsage = 1;     // bad command line or fault spec
constexpr int kExitEndpoint = 2;  // state dir, pty, port or log could not be opened, or another
                                  // cellsim runs on the state dir

/// cellsim's command line.
struct CellsimOptions {
  std::string state_dir;             ///< endpoints.json, printer.tty and device logs go here
  std::string faults_text;           ///< key=value,... (sim/README.md)
  double time_scale = 1;             ///< device seconds per wall second
  std::uint64_t seed = 1;            ///< seed of every fault's random stream
  int baud = 115200;                 ///< emulated printer line rate, baud
  bool advanced_ok = false;          ///< printer answers `ok N.. P.. B..`
  std::uint16_t dispenser_port = 0;  ///< Modbus TCP port of the dispenser (0 = any free port)
  std::uint16_t tilt_port = 0;       ///< Modbus TCP port of the tilt table (0 = any free port)
  int dispenser_unit = 1;            ///< dispenser's unit id on the RTU line
  int tilt_unit = 2;                 ///< tilt table's unit id on the RTU line
};

// Parses the command line into `o`; returns an exit code when cellsim must stop (help, error).
std::optional<int> parse_options(int argc, char** argv, CellsimOptions& o) {
  CLI::App app{
      "cellsim: the simulated FlexCast workcell (a Marlin printer on a pty, the dispenser "
      "and the tilt table on Modbus TCP and on one RTU pty)"};
  app.name("cellsim");
  app.footer(
      "Exit codes: 0 stopped by SIGINT or SIGTERM, 1 usage error or bad fault spec, 2 the state "
      "dir, a pty, a port or a log cannot be opened, or another cellsim runs on the state dir.");
  app.set_version_flag("--version", std::string("cellsim ") + FLEXCAST_VERSION + " (commit " +
                                        FLEXCAST_GIT_COMMIT + ")");
  app.add_option("--state-dir", o.state_dir,
                 "endpoints.json, printer.tty symlink and device logs go here")
      ->required();
  app.add_option("--time-scale", o.time_scale, "device seconds per wall second")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--faults", o.faults_text,
                 "key=value,... (see sim/README.md), e.g. printer.corrupt=0.01");
  app.add_option("--seed", o.seed, "seed of every fault's random stream")->capture_default_str();
  app.add_option("--baud", o.baud, "emulated printer line rate")
      ->check(CLI::Range(300, 4000000))
      ->capture_default_str();
  app.add_flag("--advanced-ok", o.advanced_ok, "printer answers `ok N.. P.. B..` (ADVANCED_OK)");
  app.add_option("--dispenser-port", o.dispenser_port,
                 "Modbus TCP port of the dispenser (0 = any free port)");
  app.add_option("--tilt-port", o.tilt_port, "Modbus TCP port of the tilt table (0 = any free)");
  app.add_option("--dispenser-unit", o.dispenser_unit, "dispenser's unit id on the RTU line")
      ->check(CLI::Range(flexcast::modbus::kMinUnitId, flexcast::modbus::kMaxUnitId))
      ->capture_default_str();
  app.add_option("--tilt-unit", o.tilt_unit, "tilt table's unit id on the RTU line")
      ->check(CLI::Range(flexcast::modbus::kMinUnitId, flexcast::modbus::kMaxUnitId))
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForVersion& e) {
    std::printf("%s\n", e.what());
    return kExitOk;
  } catch (const CLI::Success& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "cellsim: %s (cellsim --help for usage)\n", e.what());
    return kExitUsage;
  }
  if (o.dispenser_unit == o.tilt_unit) {
    std::fprintf(stderr, "cellsim: the dispenser and the tilt table need different unit ids\n");
    return kExitUsage;
  }
  return std::nullopt;
}

// Holds DIR/cellsim.lock for the life of the process, so that a second cellsim on the same
// state dir is refused instead of replacing endpoints.json under the first one. The kernel drops
// the lock when the process ends, however it ends. Returns an error message, or "".
std::string lock_state_dir(const std::filesystem::path& dir) {
  const std::filesystem::path path = dir / "cellsim.lock";
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return "cannot open " + path.string() + ": " + std::strerror(errno);
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    char pid[32] = {};
    const ssize_t n = ::pread(fd, pid, sizeof pid - 1, 0);
    ::close(fd);
    const std::string who = n > 0 ? "cellsim " + std::string(pid, static_cast<std::size_t>(n))
                                  : std::string("another cellsim");
    return who + " is already running on " + dir.string() +
           "; stop it first, or use another --state-dir";
  }
  const std::string me = std::to_string(::getpid());
  if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, me.data(), me.size(), 0) < 0)
    return "cannot write " + path.string() + ": " + std::strerror(errno);
  return "";  // fd stays open (and locked) until the process ends
}

std::FILE* open_csv(const std::filesystem::path& path, const char* header) {
  const bool fresh = !std::filesystem::exists(path) || std::filesystem::file_size(path) == 0;
  std::FILE* file = std::fopen(path.c_str(), "a");
  if (file && fresh) {
    std::fputs(header, file);
    std::fflush(file);
  }
  return file;
}

// The endpoints.json every client of cellsim reads (DESIGN.md: the simulator contract).
nlohmann::json endpoints_json(const CellsimOptions& o, const PrinterPort& printer,
                              const std::string& printer_link, const ModbusTcpServer& dispenser,
                              const ModbusTcpServer& tilt, const ModbusRtuServer& rtu,
                              const std::filesystem::path& dir) {
  return {
      {"printer",
       {{"pty", printer.pty_path()},
        {"link", printer_link},
        {"baud", o.baud},
        {"protocol", "marlin"},
        {"advanced_ok", o.advanced_ok}}},
      {"dispenser",
       {{"tcp", {{"host", "127.0.0.1"}, {"port", dispenser.port()}}},
        {"unit_id", o.dispenser_unit}}},
      {"tilt", {{"tcp", {{"host", "127.0.0.1"}, {"port", tilt.port()}}}, {"unit_id", o.tilt_unit}}},
      {"modbus_rtu",
       {{"pty", rtu.pty_path()},
        {"link", (dir / "modbus_rtu.tty").string()},
        {"baud", 19200},
        {"parity", "E"},
        {"data_bits", 8},
        {"stop_bits", 1},
        {"units", {{"dispenser", o.dispenser_unit}, {"tilt", o.tilt_unit}}}}},
      {"time_scale", o.time_scale},
      {"seed", o.seed},
      {"faults", o.faults_text},
      {"pid", static_cast<long>(::getpid())}};
}

// Writes endpoints.json atomically (a temporary file, then a rename); returns an error or "".
std::string write_endpoints(const std::filesystem::path& dir, const nlohmann::json& endpoints) {
  const auto tmp = dir / "endpoints.json.tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << endpoints.dump(2) << "\n";
    if (!out) return "cannot write " + tmp.string();
  }
  std::error_code ec;
  std::filesystem::rename(tmp, dir / "endpoints.json", ec);
  return ec ? "cannot write endpoints.json: " + ec.message() : "";
}

int fail_endpoint(const std::string& what) {
  std::fprintf(stderr, "cellsim: %s\n", what.c_str());
  return kExitEndpoint;
}

// Creates the state dir and takes its lock; returns an error message or "".
std::string prepare_state_dir(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return "cannot create " + dir.string() + ": " + ec.message();
  return lock_state_dir(dir);
}

// The printer on its pty, logging every executed command.
PrinterPortOptions printer_port_options(const CellsimOptions& o, const FaultSpec& faults,
                                        const std::filesystem::path& dir) {
  PrinterPortOptions options;
  options.baud = o.baud;
  options.link_path = (dir / "printer.tty").string();
  options.executed_log = (dir / "printer_executed.gcode").string();
  options.printer.time_scale = o.time_scale;
  options.printer.advanced_ok = o.advanced_ok;
  options.printer.seed = device_seed(o.seed, "printer");
  options.printer.faults = faults.printer;
  return options;
}

// The dispenser, keeping its counters in DIR/dispenser_nv.json and logging every shot.
DispenserOptions dispenser_options(const CellsimOptions& o, const FaultSpec& faults,
                                   const std::filesystem::path& dir, std::FILE* shots_log) {
  DispenserOptions options;
  options.time_scale = o.time_scale;
  options.nv_path = (dir / "dispenser_nv.json").string();
  options.seed = device_seed(o.seed, "dispenser");
  options.faults = faults.dispenser;
  options.on_shot = [shots_log](const ShotRecord& r) {
    std::fprintf(shots_log, "%u,%.0f,%.0f,%.3f,%.3f,%s\n", r.shot_id, r.a_ul, r.b_ul, r.start_s,
                 r.end_s, r.result.c_str());
    std::fflush(shots_log);
  };
  return options;
}

// The tilt table, logging every move.
TiltOptions tilt_options(const CellsimOptions& o, const FaultSpec& faults, std::FILE* moves_log) {
  TiltOptions options;
  options.seed = device_seed(o.seed, "tilt");
  options.faults = faults.tilt;
  options.on_move = [moves_log](const TiltMoveRecord& r) {
    std::fprintf(moves_log, "%ld,%s,%.2f,%.2f,%.3f,%.3f,%s\n", r.index, r.kind.c_str(), r.from_deg,
                 r.to_deg, r.start_s, r.end_s, r.result.c_str());
    std::fflush(moves_log);
  };
  return options;
}

}  // namespace

int main(int argc, char** argv) {
  CellsimOptions o;
  if (const std::optional<int> code = parse_options(argc, argv, o)) return *code;
  const FaultParseResult faults = parse_fault_spec(o.faults_text);
  if (!faults.error.empty()) {
    std::fprintf(stderr, "cellsim: %s\n", faults.error.c_str());
    return kExitUsage;
  }
  const std::filesystem::path dir(o.state_dir);
  if (const std::string error = prepare_state_dir(dir); !error.empty()) return fail_endpoint(error);

  const SimClock clock(o.time_scale);
  boost::asio::io_context printer_io;
  boost::asio::io_context modbus_io;

  const PrinterPortOptions printer_options = printer_port_options(o, faults.faults, dir);
  PrinterPort printer(printer_io, clock, printer_options);
  if (auto ec = printer.open())
    return fail_endpoint("cannot open the printer pty: " + ec.message());

  std::FILE* shots_log =
      open_csv(dir / "dispenser_shots.csv", "shot_id,a_ul,b_ul,start_s,end_s,result\n");
  std::FILE* moves_log =
      open_csv(dir / "tilt_moves.csv", "move,kind,from_deg,to_deg,start_s,end_s,result\n");
  if (!shots_log || !moves_log)
    return fail_endpoint("cannot open the device logs in " + o.state_dir);
  ResinDispenser dispenser(dispenser_options(o, faults.faults, dir, shots_log));
  TiltTable tilt(tilt_options(o, faults.faults, moves_log));

  ModbusTcpServer dispenser_server(modbus_io, clock, dispenser);
  ModbusTcpServer tilt_server(modbus_io, clock, tilt);
  if (auto ec = dispenser_server.open("127.0.0.1", o.dispenser_port))
    return fail_endpoint("cannot listen for the dispenser: " + ec.message());
  if (auto ec = tilt_server.open("127.0.0.1", o.tilt_port))
    return fail_endpoint("cannot listen for the tilt table: " + ec.message());
  ModbusRtuServer rtu(modbus_io, clock, 19200);
  rtu.add_device(o.dispenser_unit, dispenser);
  rtu.add_device(o.tilt_unit, tilt);
  if (auto ec = rtu.open((dir / "modbus_rtu.tty").string()))
    return fail_endpoint("cannot open the Modbus RTU pty: " + ec.message());
  const std::string written =
      write_endpoints(dir, endpoints_json(o, printer, printer_options.link_path, dispenser_server,
                                          tilt_server, rtu, dir));
  if (!written.empty()) return fail_endpoint(written);

  printer.start();
  dispenser_server.start();
  tilt_server.start();
  rtu.start();
  std::thread modbus_thread([&modbus_io] { modbus_io.run(); });
  boost::asio::signal_set signals(printer_io, SIGINT, SIGTERM);
  signals.async_wait([&](const boost::system::error_code&, int) {
    printer_io.stop();
    modbus_io.stop();
  });
  std::printf("cellsim: ready, endpoints in %s\n", (dir / "endpoints.json").c_str());
  std::fflush(stdout);
  printer_io.run();
  modbus_io.stop();
  modbus_thread.join();
  std::fclose(shots_log);
  std::fclose(moves_log);
  const PrinterStats& stats = printer.printer().stats();
  std::fprintf(
      stderr,
      "cellsim: stopped; printer executed %llu commands, %llu line errors, %llu bytes dropped\n",
      static_cast<unsigned long long>(stats.commands_executed),
      static_cast<unsigned long long>(stats.line_errors),
      static_cast<unsigned long long>(stats.bytes_dropped));
  return kExitOk;
}
