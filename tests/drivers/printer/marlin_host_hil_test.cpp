// Hardware-in-the-loop tests of the Marlin host: the real driver against the real cellsim
// binary over its pseudo-terminal, streaming a PrusaSlicer-sliced part under faults.
#include "drivers/printer/marlin_host.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <boost/asio/io_context.hpp>
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>

#include "drivers/emergency_stop.h"
#include "tests/drivers/helpers/cellsim_process.h"
#include "tests/drivers/helpers/hil.h"

namespace flexcast::drivers {
namespace {

using namespace std::chrono_literals;
using testing::CellsimProcess;
using testing::run_until;

/// A stream's completion as a test sees it.
struct StreamOutcome {
  std::error_code result = make_error_code(DriverError::kBusy);  ///< kBusy until it completes
  JobSummary summary;                                            ///< the completion's summary
  int completions = 0;                                           ///< how often it completed
};

class DriversMarlinHostHil : public ::testing::Test {
 protected:
  void start_sim(std::vector<std::string> args) {
    ASSERT_TRUE(sim_.start(args)) << sim_.stderr_text();
  }
  MarlinHostOptions host_options(std::size_t window = 1) {
    MarlinHostOptions options;
    options.serial.port = sim_.printer_link;
    options.start_wait_s = 0.1;
    options.sync_timeout_s = 0.5;
    options.response_timeout_s = 0.4;
    options.window_lines = window;
    return options;
  }
  void activate(MarlinHost& host) {
    std::error_code result = make_error_code(DriverError::kBusy);
    host.set_event_handler([this](const DeviceEvent& e) { events_.push_back(e); });
    host.activate([&](std::error_code ec) { result = ec; });
    ASSERT_TRUE(run_until(
        io_, [&] { return result != make_error_code(DriverError::kBusy); }, 5s));
    ASSERT_FALSE(result) << result.message() << ": " << host.read().last_error;
    ASSERT_EQ(host.read().state, PrinterState::kIdle);
  }
  /// Streams `job` through `host`, which must accept it; the outcome fills in on completion.
  std::shared_ptr<StreamOutcome> start_stream(MarlinHost& host, const GcodeJob& job) {
    auto outcome = std::make_shared<StreamOutcome>();
    EXPECT_EQ(host.stream(job,
                          [outcome](std::error_code ec, const JobSummary& s) {
                            outcome->result = ec;
                            outcome->summary = s;
                            ++outcome->completions;
                          }),
              ReturnType::kOk);
    return outcome;
  }
  /// Runs until `stream` has completed or `limit` passes; true when it completed.
  bool ended(const std::shared_ptr<StreamOutcome>& stream, std::chrono::seconds limit) {
    return run_until(
        io_, [&] { return stream->completions > 0; }, limit);
  }
  GcodeJob sliced_part() {
    auto loaded = load_gcode_file(testing::driver_test_data("box_20x20x3.gcode"));
    EXPECT_TRUE(loaded.error.empty()) << loaded.error;
    return loaded.job;
  }
  std::vector<std::string> executed_job_lines() {
    return testing::without_housekeeping(sim_.log_lines("printer_executed.gcode"));
  }
  // A job's commands followed by the M400 the host sends after them.
  static std::vector<std::string> with_drain(std::vector<std::string> commands) {
    commands.push_back("M400");
    return commands;
  }
  bool saw(EventKind kind) const {
    return std::any_of(events_.begin(), events_.end(),
                       [&](const DeviceEvent& e) { return e.kind == kind; });
  }

  boost::asio::io_context io_;
  CellsimProcess sim_;
  std::vector<DeviceEvent> events_;
};

TEST_F(DriversMarlinHostHil, SynchronisesAndAnswersASingleCommand) {
  start_sim({"--time-scale", "10"});
  MarlinHost host(io_, host_options());
  activate(host);
  std::vector<std::string> reply;
  std::error_code ec = make_error_code(DriverError::kBusy);
  ASSERT_EQ(host.send("M105",
                      [&](std::error_code e, const std::vector<std::string>& lines) {
                        ec = e;
                        reply = lines;
                      }),
            ReturnType::kOk);
  ASSERT_TRUE(run_until(
      io_, [&] { return ec != make_error_code(DriverError::kBusy); }, 3s));
  ASSERT_FALSE(ec) << ec.message();
  ASSERT_FALSE(reply.empty());
  EXPECT_EQ(reply.back().rfind("ok T:", 0), 0u) << reply.back();
  // M155 S1 auto-reports arrive on their own (the M105 above is answered: wait for a report).
  EXPECT_TRUE(run_until(
      io_, [&] { return host.read().temperatures.valid; }, 5s));
  EXPECT_NEAR(host.read().temperatures.hotend_c, 25, 1);
  EXPECT_TRUE(run_until(
      io_, [&] { return saw(EventKind::kConnected); }, 1s));  // events are posted
}

class DriversMarlinHostHilBaud : public DriversMarlinHostHil,
                                 public ::testing::WithParamInterface<int> {};

TEST_P(DriversMarlinHostHilBaud, SlicedFileUnderCorruptionAndLostOksIsExecutedExactlyOnceInOrder) {
  const int baud = GetParam();
  start_sim({"--time-scale", "200", "--baud", std::to_string(baud), "--faults",
             "printer.corrupt=0.01,printer.drop_ok=0.005", "--seed", "7"});
  MarlinHostOptions options = host_options();
  options.serial.baud = baud;
  MarlinHost host(io_, options);
  activate(host);
  const GcodeJob job = sliced_part();
  ASSERT_GT(job.commands.size(), 1000u);
  ASSERT_EQ(std::count(job.commands.begin(), job.commands.end(), "M105"), 0);
  std::vector<JobProgress> progress;
  host.set_progress_handler([&](const JobProgress& p) { progress.push_back(p); });
  const auto stream = start_stream(host, job);
  ASSERT_TRUE(ended(stream, 90s));
  ASSERT_FALSE(stream->result) << stream->result.message() << ": " << host.read().last_error;
  const JobSummary& summary = stream->summary;
  EXPECT_EQ(summary.progress.lines_done, job.commands.size());
  // The faults really happened and were recovered from.
  EXPECT_GT(summary.link.resend_requests, 0u);
  EXPECT_GT(summary.link.lost_oks, 0u);
  run_until(
      io_, [&] { return executed_job_lines().size() >= job.commands.size(); }, 2s);
  const std::vector<std::string> executed = executed_job_lines();
  ASSERT_EQ(executed.size(), job.commands.size() + 1);
  EXPECT_EQ(executed.back(), "M400");  // the host's: the job ends when the moves are done
  for (std::size_t i = 0; i < job.commands.size(); ++i) {
    ASSERT_EQ(executed[i], job.commands[i])
        << "command " << i << " (file line " << job.source_lines[i] << ")";
  }
  // Progress rose monotonically to 100 % and the slicer's M73 gave a time left.
  ASSERT_GE(progress.size(), 2u);
  for (std::size_t i = 1; i < progress.size(); ++i)
    EXPECT_GE(progress[i].percent, progress[i - 1].percent);
  EXPECT_DOUBLE_EQ(progress.back().percent, 100.0);
  EXPECT_TRUE(std::any_of(progress.begin(), progress.end(), [](const JobProgress& p) {
    return p.time_left_s && *p.time_left_s > 0;
  }));
  EXPECT_TRUE(run_until(
      io_, [&] { return saw(EventKind::kJobFinished); }, 1s));  // events are posted
}

INSTANTIATE_TEST_SUITE_P(DriversLineRates, DriversMarlinHostHilBaud,
                         ::testing::Values(115200, 250000));

// printer.corrupt_reply (sim/README.md): a reply line garbled on its way to the host, so an
// `ok` may be unreadable. The host must treat it as lost (poke, then carry on), never resend a
// line the printer already ran, and never skip one.
TEST_F(DriversMarlinHostHil, GarbledRepliesStillRunEveryLineOfASlicedFileOnceInOrder) {
  start_sim({"--time-scale", "200", "--faults", "printer.corrupt_reply=0.005", "--seed", "5"});
  MarlinHost host(io_, host_options());
  activate(host);
  const GcodeJob job = sliced_part();
  const auto stream = start_stream(host, job);
  ASSERT_TRUE(ended(stream, 120s));
  ASSERT_FALSE(stream->result) << stream->result.message() << ": " << host.read().last_error;
  const JobSummary& summary = stream->summary;
  EXPECT_EQ(summary.progress.lines_done, job.commands.size());
  EXPECT_GT(summary.link.lost_oks + summary.link.timeouts, 0u) << "the fault never hit an ok";
  run_until(
      io_, [&] { return executed_job_lines().size() >= job.commands.size() + 1; }, 2s);
  EXPECT_EQ(executed_job_lines(), with_drain(job.commands));
}

TEST_F(DriversMarlinHostHil, AdvancedOkWindowUnderCorruptionAndLostOksKeepsEveryLineExactlyOnce) {
  start_sim({"--time-scale", "200", "--advanced-ok", "--faults",
             "printer.corrupt=0.01,printer.drop_ok=0.005", "--seed", "3"});
  MarlinHost host(io_, host_options(4));
  activate(host);
  const GcodeJob job = sliced_part();
  const auto stream = start_stream(host, job);
  ASSERT_TRUE(ended(stream, 90s));
  ASSERT_FALSE(stream->result) << stream->result.message() << ": " << host.read().last_error;
  EXPECT_GT(stream->summary.link.resend_requests, 0u);
  run_until(
      io_, [&] { return executed_job_lines().size() >= job.commands.size(); }, 2s);
  EXPECT_EQ(executed_job_lines(), with_drain(job.commands));
}

// Where the head ends after `commands` (absolute X Y Z, mm), replayed independently of the
// driver and the simulator: G28 homes the axes it names (all when none), G90/G91, G92, G0/G1.
std::array<double, 3> head_after(const std::vector<std::string>& commands) {
  std::array<double, 3> at{0, 0, 0};
  bool relative = false;
  for (const std::string& c : commands) {
    std::istringstream words(c);
    std::string code;
    words >> code;
    std::map<char, std::optional<double>> args;
    for (std::string w; words >> w;)
      args[w[0]] = w.size() > 1 ? std::optional<double>(std::stod(w.substr(1))) : std::nullopt;
    if (code == "G90" || code == "G91") relative = code == "G91";
    for (int axis = 0; axis < 3; ++axis) {
      const char letter = "XYZ"[axis];
      const auto arg = args.find(letter);
      if (code == "G28" && (args.empty() || arg != args.end())) at[axis] = 0;
      if (arg == args.end() || !arg->second) continue;
      if (code == "G92") at[axis] = *arg->second;
      if (code == "G0" || code == "G1")
        at[axis] = relative ? at[axis] + *arg->second : *arg->second;
    }
  }
  return at;
}

// Sends `command` through the host and returns the lines the printer answered.
std::vector<std::string> ask(boost::asio::io_context& io, MarlinHost& host,
                             const std::string& command) {
  std::vector<std::string> reply;
  bool done = false;
  EXPECT_EQ(host.send(command,
                      [&](std::error_code ec, const std::vector<std::string>& lines) {
                        EXPECT_FALSE(ec) << command << ": " << ec.message();
                        reply = lines;
                        done = true;
                      }),
            ReturnType::kOk);
  EXPECT_TRUE(run_until(
      io, [&] { return done; }, 10s))
      << command << " unanswered";
  return reply;
}

// M114 through the host: X Y Z of its "X:.. Y:.. Z:.." line.
std::array<double, 3> head_position(boost::asio::io_context& io, MarlinHost& host) {
  std::array<double, 3> at{-1, -1, -1};
  for (const std::string& line : ask(io, host, "M114")) {
    if (std::sscanf(line.c_str(), "X:%lf Y:%lf Z:%lf", &at[0], &at[1], &at[2]) == 3) return at;
  }
  ADD_FAILURE() << "no position in the M114 answer";
  return at;
}

TEST_F(DriversMarlinHostHil, PauseParksOnceTheQueueHasDrainedHoldsTheHeatersAndResumeReturns) {
  start_sim({"--time-scale", "200"});
  MarlinHost host(io_, host_options());
  activate(host);
  const GcodeJob job = sliced_part();
  const auto stream = start_stream(host, job);
  ASSERT_TRUE(run_until(
      io_, [&] { return host.read().job && host.read().job->lines_done >= 300; }, 30s));
  ASSERT_EQ(host.pause(), ReturnType::kOk);
  ASSERT_TRUE(run_until(
      io_, [&] { return host.read().parked; }, 30s))
      << "never parked";
  const PrinterStatus paused = host.read();
  EXPECT_EQ(paused.state, PrinterState::kPaused);
  const std::size_t held = paused.job->lines_done;
  ASSERT_LT(held, job.commands.size());
  const std::vector<std::string> before(job.commands.begin(), job.commands.begin() + held);
  // Parked once the queue drained: every line sent before the pause ran, then the park moves.
  std::vector<std::string> expected = before;
  const MarlinHostOptions defaults;
  expected.insert(expected.end(), defaults.park_commands.begin(), defaults.park_commands.end());
  EXPECT_EQ(executed_job_lines(), expected);
  // The head is lifted 10 mm above where the job left it, aside at the park point.
  const std::array<double, 3> left = head_after(before);
  const std::array<double, 3> parked = head_position(io_, host);
  EXPECT_NEAR(parked[0], 10, 0.01);
  EXPECT_NEAR(parked[1], 10, 0.01);
  EXPECT_NEAR(parked[2], left[2] + 10, 0.01);
  // The heaters hold their targets (the file heats the hotend to 200 °C), as the printer says.
  EXPECT_EQ(paused.temperatures.hotend_target_c, 200);
  bool reported = false;
  for (const std::string& line : ask(io_, host, "M105"))
    reported |= line.find(" /200.00") != std::string::npos;
  EXPECT_TRUE(reported) << "the hotend target is not 200 °C any more";
  // Two answered round trips later, still no job line went out: nothing is sent while parked.
  expected.insert(expected.end(), {"M114"});
  EXPECT_EQ(executed_job_lines(), expected);
  EXPECT_EQ(host.read().job->lines_done, held);

  ASSERT_EQ(host.resume(), ReturnType::kOk);
  EXPECT_FALSE(host.read().parked);
  ASSERT_TRUE(ended(stream, 60s));
  EXPECT_FALSE(stream->result) << stream->result.message();
  // Back over the print, down to it, the job's modes again (absolute, absolute E, its last
  // feedrate), then the rest of the job exactly once.
  std::string feedrate;
  for (const std::string& c : before) {
    if (c.rfind("G1 ", 0) == 0 && c.find(" F") != std::string::npos)
      feedrate = c.substr(c.find(" F") + 1, c.find(' ', c.find(" F") + 1) - c.find(" F") - 1);
  }
  expected.insert(expected.end(), defaults.unpark_commands.begin(), defaults.unpark_commands.end());
  expected.insert(expected.end(), {"G90", "M82", "G1 " + feedrate});
  expected.insert(expected.end(), job.commands.begin() + held, job.commands.end());
  expected.push_back("M400");
  run_until(
      io_, [&] { return executed_job_lines().size() >= expected.size(); }, 2s);
  EXPECT_EQ(executed_job_lines(), expected);
}

TEST_F(DriversMarlinHostHil, PrinterResetMidStreamEndsTheJobAndNothingIsRepeated) {
  start_sim({"--time-scale", "200", "--faults", "printer.reset_at_line=400"});
  MarlinHost host(io_, host_options());
  activate(host);
  const GcodeJob job = sliced_part();
  const auto stream = start_stream(host, job);
  ASSERT_TRUE(ended(stream, 60s));
  const auto reset_seen = std::find_if(events_.begin(), events_.end(), [](const DeviceEvent& e) {
    return e.kind == EventKind::kPrinterReset;
  });
  ASSERT_NE(reset_seen, events_.end());
  EXPECT_EQ(stream->result, make_error_code(DriverError::kPrinterReset));
  // The host re-synchronises on its own and stays idle; the job is not continued or replayed.
  ASSERT_TRUE(run_until(
      io_, [&] { return host.read().state == PrinterState::kIdle; }, 3s));
  testing::run_for(io_, 1000ms);
  const std::vector<std::string> executed = executed_job_lines();
  ASSERT_LT(executed.size(), job.commands.size());
  ASSERT_GT(executed.size(), 350u);
  // What ran is exactly the start of the file: no line lost before the reset, none twice.
  for (std::size_t i = 0; i < executed.size(); ++i) ASSERT_EQ(executed[i], job.commands[i]) << i;
}

TEST_F(DriversMarlinHostHil, ThermalRunawayAbortsTheJobAndRaisesAnAlarm) {
  start_sim({"--time-scale", "100", "--faults", "printer.thermal_runaway_at_s=120"});
  MarlinHost host(io_, host_options());
  activate(host);
  const auto stream = start_stream(host, sliced_part());
  ASSERT_TRUE(ended(stream, 30s));
  EXPECT_EQ(stream->result, make_error_code(DriverError::kPrinterHalted));
  EXPECT_TRUE(run_until(
      io_, [&] { return saw(EventKind::kThermalRunaway); }, 1s));  // events are posted
  EXPECT_EQ(host.read().state, PrinterState::kHalted);
  // Reported from the runaway line itself, not found by the silence that follows it.
  EXPECT_NE(host.read().last_error.find("Thermal Runaway"), std::string::npos)
      << host.read().last_error;
  const std::size_t executed = executed_job_lines().size();
  testing::run_for(io_, 500ms);
  EXPECT_EQ(executed_job_lines().size(), executed);
}

TEST_F(DriversMarlinHostHil, SimulatorKilledIsReportedAsLinkLost) {
  start_sim({"--time-scale", "100"});
  MarlinHost host(io_, host_options());
  activate(host);
  const auto stream = start_stream(host, sliced_part());
  ASSERT_TRUE(run_until(
      io_, [&] { return host.read().job && host.read().job->lines_done > 50; }, 10s));
  sim_.kill_now();
  const auto killed = std::chrono::steady_clock::now();
  ASSERT_TRUE(ended(stream, 5s));
  EXPECT_LT(std::chrono::steady_clock::now() - killed, 1s);
  EXPECT_EQ(stream->result, make_error_code(DriverError::kLinkLost));
  EXPECT_TRUE(run_until(
      io_, [&] { return saw(EventKind::kLinkLost); }, 1s));  // events are posted
  EXPECT_EQ(host.read().state, PrinterState::kLinkLost);
}

TEST_F(DriversMarlinHostHil, EmergencyStopOvertakesTheQueueAndHaltsThePrinter) {
  start_sim({"--time-scale", "1"});
  MarlinHost host(io_, host_options());
  activate(host);
  const auto stream = start_stream(host, sliced_part());
  // At time scale 1 the printer heats (M109) and then fills its planner: a full queue.
  ASSERT_TRUE(run_until(
      io_, [&] { return host.read().job && host.read().job->lines_done > 5; }, 10s));
  const auto before = std::chrono::steady_clock::now();
  bool on_wire = false;
  host.emergency_stop([&](std::error_code ec) { on_wire = !ec; });
  ASSERT_TRUE(run_until(
      io_,
      [&] {
        const auto log = sim_.log_lines("printer_executed.gcode");
        return std::find(log.begin(), log.end(), "M112") != log.end();
      },
      2s));
  const double latency_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - before).count();
  EXPECT_TRUE(on_wire);
  // The latency target (50 ms) is the bench's (bench/drivers); a test on shared cores only
  // records it. What the test holds is the order: M112 ran ahead of the job's queued lines.
  RecordProperty("estop_latency_ms", std::to_string(latency_ms));
  EXPECT_EQ(stream->result, make_error_code(DriverError::kAborted));
  ASSERT_TRUE(run_until(
      io_, [&] { return stream->summary.progress.lines_total > 0; }, 2s));
  EXPECT_LT(stream->summary.progress.lines_done, stream->summary.progress.lines_total)
      << "the job ran to its end before M112";
  EXPECT_EQ(host.read().state, PrinterState::kHalted);
  // Nothing more is executed.
  const std::size_t executed = sim_.log_lines("printer_executed.gcode").size();
  testing::run_for(io_, 500ms);
  EXPECT_EQ(sim_.log_lines("printer_executed.gcode").size(), executed);
}

TEST_F(DriversMarlinHostHil, AnEventHandlerThatAbortsDoesNotHideTheResetAndSeesTheNewState) {
  start_sim({"--time-scale", "200", "--faults", "printer.reset_at_line=60"});
  MarlinHost host(io_, host_options());
  activate(host);
  std::vector<PrinterState> state_at_event;
  bool job_running_at_event = true;
  host.set_event_handler([&](const DeviceEvent& e) {
    events_.push_back(e);
    if (e.kind != EventKind::kPrinterReset) return;
    state_at_event.push_back(host.read().state);
    job_running_at_event = host.read().job.has_value();
    host.abort();  // what a cautious daemon does on any fault
  });
  const auto stream = start_stream(host, sliced_part());
  ASSERT_TRUE(run_until(
      io_, [&] { return !state_at_event.empty() && stream->completions > 0; }, 20s));
  testing::run_for(io_, 200ms);
  EXPECT_EQ(stream->completions, 1);
  EXPECT_EQ(stream->result, make_error_code(DriverError::kPrinterReset));  // not kAborted
  EXPECT_FALSE(job_running_at_event);  // the job had ended when the event was delivered
  EXPECT_NE(state_at_event.front(), PrinterState::kPrinting);
}

TEST_F(DriversMarlinHostHil, EmergencyStopCompletesWhenTheLinkClosesBeforeItsWriteEnds) {
  start_sim({"--time-scale", "10"});
  MarlinHost host(io_, host_options());
  activate(host);
  bool reported = false;
  EmergencyStopReport report;
  emergency_stop_all({&host, nullptr, nullptr}, [&](const EmergencyStopReport& r) {
    report = r;
    reported = true;
  });
  host.deactivate();  // the link goes away in the same turn (daemon shutdown, unplug)
  ASSERT_TRUE(run_until(
      io_, [&] { return reported; }, 2s))
      << "emergency_stop_all never reported";
  EXPECT_TRUE(report.printer.attempted);
  EXPECT_EQ(report.printer.error, make_error_code(DriverError::kAborted));
}

TEST_F(DriversMarlinHostHil, AStreamCompletesOnlyWhenThePrinterHasFinishedMoving) {
  start_sim({"--time-scale", "1"});
  MarlinHost host(io_, host_options());
  activate(host);
  const auto start = std::chrono::steady_clock::now();
  // Homing (0.5 s), then a 150 mm move at 100 mm/s: `ok` comes when it is planned, not done.
  const auto stream = start_stream(host, make_gcode_job({"G28", "G1 X150 F6000"}));
  ASSERT_TRUE(ended(stream, 10s));
  ASSERT_FALSE(stream->result) << stream->result.message();
  EXPECT_GE(std::chrono::steady_clock::now() - start, 1500ms);
  EXPECT_EQ(executed_job_lines(), with_drain({"G28", "G1 X150 F6000"}));
}

TEST_F(DriversMarlinHostHil, AbortTurnsTheHeatersOffAndParksTheHead) {
  start_sim({"--time-scale", "5"});
  MarlinHost host(io_, host_options());
  activate(host);
  const auto stream = start_stream(
      host, make_gcode_job({"M140 S60", "M104 S200", "M109 S200", "G28", "G1 X50 F3000"}));
  ASSERT_TRUE(run_until(
      io_,
      [&] {
        const PrinterStatus s = host.read();
        return s.temperatures.hotend_target_c == 200 && s.temperatures.bed_target_c == 60 &&
               s.job && s.job->lines_done >= 2;
      },
      5s));
  ASSERT_EQ(host.abort(), ReturnType::kOk);
  ASSERT_TRUE(run_until(
      io_,
      [&] {
        const auto log = executed_job_lines();
        return std::find(log.begin(), log.end(), "G28 X Y") != log.end() &&
               host.read().temperatures.hotend_target_c == 0 &&
               host.read().temperatures.bed_target_c == 0;
      },
      5s))
      << "heaters not off or head not parked";
  EXPECT_EQ(stream->result, make_error_code(DriverError::kAborted));
  const auto log = executed_job_lines();
  const auto heaters_off = std::find(log.begin(), log.end(), "M104 S0");
  ASSERT_NE(heaters_off, log.end());
  EXPECT_LT(heaters_off - log.begin(), std::find(log.begin(), log.end(), "G28 X Y") - log.begin());
  EXPECT_EQ(std::find(log.begin(), log.end(), "G1 X50 F3000"), log.end());  // the job stopped
  EXPECT_EQ(host.read().state, PrinterState::kIdle);
}

TEST_F(DriversMarlinHostHil, AfterABoardResetTheJobNamesItsLastLineAndReconnectWorks) {
  start_sim({"--time-scale", "200", "--faults", "printer.reset_at_line=120"});
  MarlinHost host(io_, host_options());
  activate(host);
  const GcodeJob job = sliced_part();
  const auto stream = start_stream(host, job);
  ASSERT_TRUE(ended(stream, 30s));
  ASSERT_EQ(stream->result, make_error_code(DriverError::kPrinterReset));
  const JobSummary& summary = stream->summary;
  ASSERT_TRUE(summary.last_acknowledged_index.has_value());
  const std::vector<std::string> executed = executed_job_lines();
  // Every line up to the one named was executed, in order; the job can resume after it.
  ASSERT_GE(executed.size(), *summary.last_acknowledged_index + 1);
  EXPECT_EQ(executed[*summary.last_acknowledged_index], summary.last_acknowledged_command);
  EXPECT_EQ(summary.last_acknowledged_command, job.commands[*summary.last_acknowledged_index]);
  EXPECT_EQ(summary.progress.lines_done, *summary.last_acknowledged_index + 1);

  std::error_code reconnected = make_error_code(DriverError::kBusy);
  host.reconnect([&](std::error_code ec) { reconnected = ec; });
  ASSERT_TRUE(run_until(
      io_, [&] { return reconnected != make_error_code(DriverError::kBusy); }, 5s));
  ASSERT_FALSE(reconnected) << host.read().last_error;
  std::vector<std::string> reply;
  std::error_code sent = make_error_code(DriverError::kBusy);
  host.send("M105", [&](std::error_code ec, const std::vector<std::string>& lines) {
    sent = ec;
    reply = lines;
  });
  ASSERT_TRUE(run_until(
      io_, [&] { return sent != make_error_code(DriverError::kBusy); }, 3s));
  ASSERT_FALSE(sent);
  EXPECT_NE(reply.back().find("/0.00"), std::string::npos) << reply.back();  // heaters off
}

TEST_F(DriversMarlinHostHil, AnIdlePrinterIsPolledAndASilentOneIsReported) {
  start_sim({"--time-scale", "10"});
  MarlinHostOptions options = host_options();
  options.idle_poll_s = 0.3;
  options.response_timeout_s = 0.2;
  options.max_pokes = 2;
  MarlinHost host(io_, options);
  activate(host);
  const auto polls = [&] {
    const auto log = sim_.log_lines("printer_executed.gcode");
    return std::count(log.begin(), log.end(), "M105");
  };
  ASSERT_TRUE(run_until(
      io_, [&] { return polls() >= 2; }, 3s))
      << "an idle printer is polled with M105";
  sim_.freeze();  // powered but hung: the port stays open, nothing answers
  ASSERT_TRUE(run_until(
      io_, [&] { return saw(EventKind::kSilent); }, 5s))
      << "a silent idle printer must be reported";
  EXPECT_EQ(host.read().state, PrinterState::kLinkLost);
  sim_.thaw();
}

TEST_F(DriversMarlinHostHil, AHostRestartedDuringAnM109SynchronisesPastTheStaleOks) {
  start_sim({"--time-scale", "30"});  // heating to 200 °C takes about 3 s of wall time
  auto first = std::make_unique<MarlinHost>(io_, host_options());
  activate(*first);
  first->stream(make_gcode_job({"M104 S200", "M109 S200", "G28", "G1 X40 F3000"}),
                [](std::error_code, const JobSummary&) {});
  ASSERT_TRUE(run_until(
      io_, [&] { return first->read().job && first->read().job->lines_done >= 1; }, 3s));
  testing::run_for(io_, 300ms);  // M109 is blocking the firmware
  first.reset();                 // the host dies with M109 in the printer's queue

  MarlinHost second(io_, host_options());
  activate(second);  // waits out the M109 and skips its stale ok
  const GcodeJob job = make_gcode_job({"G28", "G1 X10 F3000", "G1 X20", "G1 Y10"});
  const auto stream = start_stream(second, job);
  ASSERT_TRUE(ended(stream, 10s));
  ASSERT_FALSE(stream->result) << stream->result.message() << ": " << second.read().last_error;
  std::vector<std::string> expected = {"M104 S200", "M109 S200"};
  for (const std::string& c : with_drain(job.commands)) expected.push_back(c);
  EXPECT_EQ(executed_job_lines(), expected);
}

}  // namespace
}  // namespace flexcast::drivers
