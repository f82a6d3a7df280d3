#pragma once
// The printer as the cell sees it: lifecycle, streaming a job, single commands, pause/resume,
// emergency stop, state. MarlinHost (marlin_host.h) implements it over a serial link; the cell
// never knows whether the port is a real printer or cellsim's pty.

#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "drivers/device.h"
#include "drivers/printer/gcode_job.h"

namespace flexcast::drivers {

/// Where the printer is in its lifecycle.
enum class PrinterState {
  kInactive,    ///< not activated (or deactivated)
  kConnecting,  ///< port open, waiting for `start` / the M110 answer
  kIdle,        ///< synchronised, no job
  kPrinting,    ///< streaming a job
  kPaused,      ///< job held at a line boundary
  kHalted,      ///< firmware halted (M112, thermal runaway, kill()); needs a reset
  kLinkLost,    ///< port closed or the printer stopped answering
};

/// Latest temperatures (M155 auto-report, M105 answers, heating waits).
struct PrinterTemperatures {
  bool valid = false;          ///< a report has been seen
  double hotend_c = 0;         ///< measured hotend, °C
  double hotend_target_c = 0;  ///< hotend set point, °C
  double bed_c = 0;            ///< measured bed, °C
  double bed_target_c = 0;     ///< bed set point, °C
};

/// Progress of a running job.
struct JobProgress {
  std::size_t lines_total = 0;        ///< commands in the job
  std::size_t lines_done = 0;         ///< commands acknowledged (`ok`: queued, not moved)
  std::size_t bytes_total = 0;        ///< command bytes in the job
  std::size_t bytes_done = 0;         ///< command bytes acknowledged
  double percent = 0;                 ///< 100 × bytes_done / bytes_total
  double elapsed_s = 0;               ///< since the job started, device s (pauses included)
  std::optional<double> time_left_s;  ///< from the slicer's M73 R or total estimate, s
};

/// What happened on the link during a job (or since activation for send()).
struct LinkCounters {
  std::uint64_t lines_sent = 0;       ///< numbered lines written, resent ones included
  std::uint64_t resend_requests = 0;  ///< `Resend:` requests honoured
  std::uint64_t resends_ignored = 0;  ///< duplicate resend requests ignored
  std::uint64_t lines_resent = 0;     ///< lines written again because of resends
  std::uint64_t timeouts = 0;         ///< silences that led to an M105 poke
  std::uint64_t lost_oks = 0;         ///< lines acknowledged by a poke answer (their ok was lost)
  std::uint64_t busy_seen = 0;        ///< `busy:` keep-alives
};

/// How a job ended.
struct JobSummary {
  JobProgress progress;   ///< progress at the end
  LinkCounters link;      ///< link counters of the job
  double duration_s = 0;  ///< time of the job, device s (wall s unless a scaled clock is given)
  /// Index in the job's commands of the last line the printer acknowledged (nullopt: none);
  /// after an interruption the job may continue after it, once the printer is safe.
  std::optional<std::size_t> last_acknowledged_index;
  std::string last_acknowledged_command;  ///< that line's command ("" when none)
};

/// Snapshot of the printer (read()).
struct PrinterStatus {
  PrinterState state = PrinterState::kInactive;  ///< lifecycle state
  PrinterTemperatures temperatures;              ///< last temperatures
  std::optional<JobProgress> job;                ///< the running or paused job
  LinkCounters link;                             ///< counters since activation
  std::string last_error;                        ///< last firmware error or failure, for people
  std::chrono::steady_clock::time_point time;    ///< when the snapshot was taken (driver clock)
  bool parked = false;  ///< a paused job's head is parked (its park moves are done)
};

/// Completion of a job.
using JobHandler = std::function<void(std::error_code, const JobSummary&)>;
/// Completion of one command: the lines the firmware printed for it (its `ok` line last).
using ReplyHandler = std::function<void(std::error_code, const std::vector<std::string>&)>;
/// Receives job progress (throttled).
using ProgressHandler = std::function<void(const JobProgress&)>;

/// A G-code printer.
class Printer {
 public:
  virtual ~Printer() = default;
  /// Checks the options; kBadArgument (with status().last_error) when they cannot work.
  virtual ReturnType configure() = 0;
  /// Opens the port and synchronises line numbers; `done` gets kOpenFailed/kTimeout on failure.
  virtual void activate(CompletionHandler done) = 0;
  /// Aborts any job and closes the port.
  virtual void deactivate() = 0;
  /// Streams `job`; `done` runs once at its end: when the printer has finished moving (M400
  /// answered), or with kAborted, kPrinterReset, kPrinterHalted, ...
  virtual ReturnType stream(GcodeJob job, JobHandler done) = 0;
  /// Sends one command (numbered, checksummed) and collects its reply.
  virtual ReturnType send(std::string command, ReplyHandler done) = 0;
  /// Stops sending at the next line boundary (lines in flight still complete), then parks the
  /// head away from the print; the heaters keep their targets.
  virtual ReturnType pause() = 0;
  /// Continues a paused job (the head goes back to where it was first).
  virtual ReturnType resume() = 0;
  /// Stops the job after the lines in flight (its handler gets kAborted), then makes the printer
  /// safe: heaters off, head parked (MarlinHostOptions::abort_commands).
  virtual ReturnType abort() = 0;
  /// Sends M112 ahead of everything queued; `done` runs when it is on the wire.
  virtual void emergency_stop(CompletionHandler done) = 0;
  /// Current state.
  virtual PrinterStatus read() const = 0;
  /// Receives events (reset, thermal runaway, link lost, ...).
  virtual void set_event_handler(EventHandler handler) = 0;
  /// Receives job progress.
  virtual void set_progress_handler(ProgressHandler handler) = 0;
  /// Closes and reopens the link and synchronises again (after a link loss, a halt or a board
  /// reset); `done` as for activate().
  virtual void reconnect(CompletionHandler done) {
    deactivate();
    activate(std::move(done));
  }
};

/// A readable name of a printer state ("printing").
const char* to_string(PrinterState state);

}  // namespace flexcast::drivers
