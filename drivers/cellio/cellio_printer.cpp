// cellio printer: stream a G-code file or send commands to a Marlin printer.
#include <unistd.h>

#include <boost/asio/signal_set.hpp>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "drivers/cellio/cellio_commands.h"
#include "drivers/printer/marlin_host.h"

namespace flexcast::drivers::cellio {
namespace {

std::string format_duration(double s) {
  const long total = std::lround(std::max(0.0, s));
  std::ostringstream text;
  if (total >= 3600) text << total / 3600 << "h ";
  if (total >= 60) text << (total % 3600) / 60 << "m ";
  text << total % 60 << "s";
  return text.str();
}

std::string printer_port(const PrinterFlags& flags) {
  if (!flags.port.empty()) return flags.port;
  if (!flags.common.endpoints.empty()) {
    const std::string port = read_cellsim_endpoints(flags.common.endpoints).printer_port;
    if (!port.empty()) return port;
  }
  throw UsageError{"printer needs --port P (or --endpoints FILE)"};
}

MarlinHostOptions host_options(const PrinterFlags& flags) {
  MarlinHostOptions options;
  options.clock = cell_clock(flags.common);
  options.serial.port = printer_port(flags);
  options.serial.baud = flags.baud;
  options.window_lines = static_cast<std::size_t>(flags.window);
  // A simulated printer has no boot banner to wait for after the port opens.
  const double default_wait_s = flags.common.endpoints.empty() ? options.start_wait_s : 0.1;
  options.start_wait_s = flags.start_wait_s.value_or(default_wait_s);
  options.response_timeout_s = flags.common.timeout_s.value_or(options.response_timeout_s);
  return options;
}

int activate(boost::asio::io_context& io, MarlinHost& host, std::ostream& err) {
  const std::error_code ec = wait_for(io, [&](CompletionHandler h) { host.activate(h); });
  if (!ec) return kCellioOk;
  err << "cellio: printer: " << host.read().last_error;
  if (exit_code(ec) == kCellioNoAnswer)
    err << "; a printer halted by M112 (e-stop) stays silent until its board is reset";
  err << "\n";
  return exit_code(ec);
}

// Once connected, what the printer does on its own is reported as it happens.
void report_events(MarlinHost& host, std::ostream& err) {
  host.set_event_handler([&err](const DeviceEvent& e) {
    if (e.kind == EventKind::kPrinterReset || e.kind == EventKind::kThermalRunaway ||
        e.kind == EventKind::kFirmwareError || e.kind == EventKind::kHalted ||
        e.kind == EventKind::kLinkLost) {
      err << "\ncellio: printer: " << to_string(e.kind) << ": " << e.message << "\n";
    }
  });
}

// Sends one command and waits for its reply lines.
std::error_code send_one(boost::asio::io_context& io, MarlinHost& host, const std::string& command,
                         std::vector<std::string>& reply) {
  bool done = false;
  std::error_code result;
  if (host.send(command, [&](std::error_code ec, const std::vector<std::string>& lines) {
        result = ec;
        reply = lines;
        done = true;
      }) != ReturnType::kOk) {
    throw UsageError{"'" + command + "' is not a command Marlin can take"};
  }
  run_until(io, done);
  return result;
}

int send_commands(boost::asio::io_context& io, MarlinHost& host, const PrinterFlags& flags,
                  std::ostream& out, std::ostream& err) {
  for (const std::string& command : flags.commands) {
    std::vector<std::string> reply;
    const std::error_code ec = send_one(io, host, command, reply);
    if (ec) return fail(err, ec, "printer: " + command);
    for (const std::string& r : reply) out << r << "\n";
  }
  return kCellioOk;
}

void show_progress(const JobProgress& p, bool bar, int& last_decile, std::ostream& err) {
  if (bar) {
    const int filled = static_cast<int>(p.percent / 100.0 * 30);
    err << "\r[" << std::string(filled, '#') << std::string(30 - filled, '.') << "] " << std::fixed
        << std::setprecision(1) << std::setw(5) << p.percent << "%  " << p.lines_done << "/"
        << p.lines_total << " lines";
    if (p.time_left_s) err << "  " << format_duration(*p.time_left_s) << " left   ";
    err.flush();
  } else if (static_cast<int>(p.percent / 10) != last_decile) {
    last_decile = static_cast<int>(p.percent / 10);
    err << "cellio: " << std::fixed << std::setprecision(0) << p.percent << "% (" << p.lines_done
        << "/" << p.lines_total << " lines)\n";
  }
}

int stream_file(boost::asio::io_context& io, MarlinHost& host, GcodeJob job, std::ostream& out,
                std::ostream& err) {
  const bool bar = isatty(STDERR_FILENO);
  int last_decile = -1;
  host.set_progress_handler([&](const JobProgress& p) { show_progress(p, bar, last_decile, err); });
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

}  // namespace

int run_printer(const PrinterFlags& flags, std::ostream& out, std::ostream& err) {
  GcodeJob job;
  if (flags.action == "stream") {
    GcodeLoadResult loaded = load_gcode_file(flags.file);
    if (!loaded.error.empty()) throw UsageError{loaded.error};
    job = std::move(loaded.job);
  }
  boost::asio::io_context io;
  MarlinHost host(io, host_options(flags));
  if (host.configure() != ReturnType::kOk) throw UsageError{host.read().last_error};
  if (const int code = activate(io, host, err); code != kCellioOk) return code;
  report_events(host, err);
  const int code = flags.action == "send" ? send_commands(io, host, flags, out, err)
                                          : stream_file(io, host, std::move(job), out, err);
  // The connection turned temperature auto-reports on (M155 S1); a console leaves them off,
  // as Marlin starts, so the next host sees a quiet line.
  if (host.read().state == PrinterState::kIdle) {
    std::vector<std::string> reply;
    send_one(io, host, "M155 S0", reply);
  }
  return code;
}

}  // namespace flexcast::drivers::cellio
