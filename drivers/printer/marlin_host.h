#pragma once
// The Printer over a serial link to a Marlin firmware, built on firmware_protocols' framing,
// response parser and send window.
//
//   inactive ─activate─► connecting: open port, wait ≤ start_wait_s for `start`,
//        │                 send N0 M110 N0 (retried sync_attempts times) ─ok─► M155 S<n> ─ok─┐
//        │                 │ busy/heating seen (a previous host's M109): wait on; stale oks
//        │                 │ are skipped until the `ok T:` of an unnumbered M105 probe
//        │                 └─ no answer ─► kTimeout, inactive                                 │
//        │    ┌────────────────────────────────────────────────────────────────────────────┘
//        │    ▼
//        │  idle ─stream─► printing ⇄ paused (pause/resume at a line boundary; see below)
//        │    ▲               │ all lines acknowledged ─► M400 ─ok─► idle (job handler: ok)
//        │    │               ├─ abort() ─► job kAborted, idle; M108, heaters off, park
//        │    │               ├─ `start` (reset) ─► job kPrinterReset, re-synchronise ─► idle
//        │    │               ├─ thermal runaway / kill / M112 ─► halted (job kPrinterHalted)
//        │    │               └─ other `Error:` ─► job aborted, idle
//        │  idle: M105 every idle_poll_s; unanswered (pokes) ─► kSilent + link_lost
//        │  any: EOF/EIO, or max_pokes M105 pokes unanswered ─► link_lost
//
// Pause (Marlin's PARK_HEAD_ON_PAUSE, done by the host): the heaters are left as they are.
//   pause() ─► draining: no more job lines; the lines in flight are acknowledged
//           ─► parking: park_commands (G60 save, lift, move aside, M400) ─M400 ok─► parked
//   resume() from parking/parked: unpark_commands (G61 back over the print, then down), the
//            job's G90/G91, M82/M83 and feedrate again, then the job's next line;
//            from draining: the job just goes on.
//
// Flow control (per line): send while the window allows (1 line = ping-pong; more lines only
// as far as ADVANCED_OK's free command slots allow). `ok` acknowledges the oldest line in
// flight; `Resend: n` sends n.. again (duplicate requests ignored); `busy:` and heating reports
// re-arm the silence timer; on silence an unnumbered M105 is sent, and its `ok T:` answer, if
// the line in flight is still the same, means that line's own `ok` was lost.

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "drivers/device_clock.h"
#include "drivers/printer/printer.h"
#include "drivers/serial/serial_link.h"
#include "firmware_protocols/marlin/response_parser.h"
#include "firmware_protocols/marlin/send_window.h"

namespace flexcast::drivers {

/// Configuration of a Marlin host.
struct MarlinHostOptions {
  SerialLinkOptions serial;            ///< port and baud rate
  double start_wait_s = 2.0;           ///< wait for the boot banner after opening, s
  double sync_timeout_s = 2.0;         ///< wait for the M110 answer per attempt, s
  int sync_attempts = 3;               ///< M110 attempts before activation fails
  double response_timeout_s = 4.0;     ///< silence before an M105 poke, s (Marlin busy: every 2 s)
  int max_pokes = 3;                   ///< unanswered pokes before the link is declared lost
  std::size_t window_lines = 1;        ///< lines in flight (1 = ping-pong; >1 needs ADVANCED_OK)
  int temperature_interval_s = 1;      ///< M155 S<n> auto-report period, s; 0 = off
  double progress_interval_s = 0.25;   ///< minimum time between progress callbacks, s
  std::size_t history_lines = 64;      ///< lines kept for late Resend requests
  bool finish_with_m400 = true;        ///< a job completes when an M400 after it is answered
  const DeviceClock* clock = nullptr;  ///< device time of job times and events (null: steady)
  double idle_poll_s = 5.0;  ///< M105 to an idle printer this often, s (0 = off); silence → kSilent
  /// Sent after abort() (behind M108, which ends a heating wait): heaters off, then park.
  std::vector<std::string> abort_commands = {"M104 S0",     "M140 S0", "M107",   "G91",
                                             "G1 Z10 F600", "G90",     "G28 X Y"};
  /// Sent once a paused job's lines in flight are acknowledged: save the position (G60 needs
  /// Marlin's SAVED_POSITIONS), lift 10 mm, move aside, wait for the moves (M400: then parked).
  std::vector<std::string> park_commands = {"G60 S0",           "G91", "G1 Z10 F600", "G90",
                                            "G1 X10 Y10 F6000", "M400"};
  /// Sent by resume() after a park, before the job's modes and next line: back over the print
  /// at the lifted height, then down to it.
  std::vector<std::string> unpark_commands = {"G61 S0 X Y F6000", "G61 S0 Z F600"};
};

/// Marlin host on a serial link.
class MarlinHost final : public Printer {
 public:
  /// A host whose handlers run on `io`.
  MarlinHost(boost::asio::io_context& io, const MarlinHostOptions& options);
  ~MarlinHost() override;

  ReturnType configure() override;
  void activate(CompletionHandler done) override;
  void deactivate() override;
  ReturnType stream(GcodeJob job, JobHandler done) override;
  ReturnType send(std::string command, ReplyHandler done) override;
  ReturnType pause() override;
  ReturnType resume() override;
  ReturnType abort() override;
  void emergency_stop(CompletionHandler done) override;
  PrinterStatus read() const override;
  void set_event_handler(EventHandler handler) override { on_event_ = std::move(handler); }
  void set_progress_handler(ProgressHandler handler) override { on_progress_ = std::move(handler); }

 private:
  enum class Origin { kSync, kHousekeeping, kUser, kJob };
  struct Sent {
    Origin origin = Origin::kJob;
    std::size_t job_index = 0;
    ReplyHandler reply;
  };
  struct UserCommand {
    std::string command;
    ReplyHandler reply;
    Origin origin = Origin::kUser;
    bool park = false;  // one of park_commands (dropped when the job ends first)
  };
  enum class Park { kNone, kDraining, kParking, kParked };
  struct Job {
    GcodeJob gcode;
    JobHandler done;
    std::size_t next_index = 0;
    std::size_t lines_done = 0;
    std::optional<std::size_t> last_acked_index;
    bool drain_sent = false;
    bool drained = false;
    std::size_t bytes_total = 0;
    std::size_t bytes_done = 0;
    std::optional<double> m73_left_min;
    std::chrono::steady_clock::time_point started;
    LinkCounters link_at_start;
    JobModes modes;  // of the lines sent so far
  };

  void on_bytes(std::error_code ec, std::string_view bytes);
  void on_line(const std::string& line);
  void on_ok(const marlin::Response& response);
  void acknowledge_through(long oldest_in_flight);
  void on_resend(const marlin::Response& response);
  void on_error_line(const marlin::Response& response);
  void on_start();
  void begin_sync();
  void send_sync_line();
  void sync_done();
  void arm_sync_timer();
  bool on_connecting_ok(const marlin::Response& r);
  void pump();
  bool job_lines_in_flight() const;
  void queue_park();
  void drop_queued_park();
  void send_numbered(const std::string& command, Sent sent);
  void note_busy();  // a busy or heating-wait report (see marlin_host.cpp)
  void arm_silence_timer();
  void on_silence();
  void finish_job(std::error_code ec);
  void make_safe();
  void schedule_idle_poll();
  void fail_pending(std::error_code ec);
  void link_lost(std::error_code ec, const std::string& why);
  void emit(EventKind kind, std::string message);
  const DeviceClock& clock() const;
  void report_progress(bool force);
  JobProgress progress() const;
  long oldest_in_flight() const;

  boost::asio::io_context& io_;
  MarlinHostOptions options_;
  SerialLink link_;
  marlin::LineSplitter splitter_;
  marlin::SendWindow window_;
  boost::asio::steady_timer silence_timer_;
  boost::asio::steady_timer sync_timer_;
  boost::asio::steady_timer idle_timer_;
  PrinterState state_ = PrinterState::kInactive;
  bool configured_ = false;
  CompletionHandler activate_done_;
  int sync_attempt_ = 0;
  bool synced_once_ = false;
  bool stale_suspected_ = false;        // a busy printer may still answer a previous host
  bool probe_sent_ = false;             // the M105 whose `ok T:` ends the synchronisation
  bool busy_while_connecting_ = false;  // busy/heating seen while connecting
  std::chrono::steady_clock::time_point last_busy_seen_{};
  bool paused_ = false;
  Park park_ = Park::kNone;
  std::map<long, Sent> unacked_;
  std::deque<UserCommand> user_queue_;
  std::vector<std::string> reply_lines_;
  std::optional<Job> job_;
  int pokes_outstanding_ = 0;
  int pokes_in_a_row_ = 0;
  long poke_for_line_ = -1;
  std::optional<int> queue_free_;
  std::size_t credit_limit_ = 0;
  PrinterTemperatures temperatures_;
  LinkCounters counters_;
  std::string last_error_;
  std::chrono::steady_clock::time_point last_progress_{};
  EventHandler on_event_;
  ProgressHandler on_progress_;
  std::shared_ptr<bool> alive_ = std::make_shared<bool>(true);
};

}  // namespace flexcast::drivers
