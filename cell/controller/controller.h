#pragma once
// The batch controller: wires the configuration, the journal, the batch model and the three
// drivers on the cell's one io_context thread, and is the CellApi the HTTP server serves.
//
//   submit ─► Idle ─start─► Starting (alarms cleared, table homed) ─► Execute
//   Execute: pump() after every completion —
//     printer:  a mold without support ─► [bed-clear prompt: the last print is on the bed, no
//               ejector] ─► journal support "printing" ─► stream ─► journal result
//     each tray: supports ─► [mold change] ─► prepare prompt ─► pour: journal shot ─► shot
//                ─► journal result (one per mold) ─► home? ─► journal rock ─► rock ─► journal
//                ─► cure timer (demold_s) ─► demold prompts ─► next cycle | idle
//     target of good replicas reached, nothing in progress ─► Complete
//   device alarm / low resin / lost link ─► Suspending ─► Suspended (fault or refill prompt)
//   start-up with an active batch in the journal ─► Held; reconcile() with the devices first.
//
// Every device command is issued from the completion of the journal write that records it, and
// its result is journalled from the device's completion (journal/journal.h says why that never
// stalls the drivers).

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <tuple>

#include "cell/api/cell_api.h"
#include "cell/batch/batch_model.h"
#include "cell/batch/dry_run.h"
#include "cell/config/cell_config.h"
#include "cell/controller/async_chain.h"
#include "cell/controller/cell_clock.h"
#include "cell/controller/cell_devices.h"
#include "cell/journal/batch_store.h"
#include "cell/journal/journal.h"

namespace flexcast::cell {

/// The operator stand-in of --auto-operator.
struct AutoOperator {
  double delay_s = 30;         ///< cell seconds before a prompt is answered
  double faulty_fraction = 0;  ///< fraction of demolded replicas marked faulty
};

/// How the controller runs.
struct ControllerOptions {
  CellConfig config;                          ///< the cell
  std::optional<AutoOperator> auto_operator;  ///< answer prompts automatically
};

/// The batch controller.
class Controller final : public CellApi {
 public:
  /// A controller of `devices` (which must outlive it) on `io`.
  Controller(boost::asio::io_context& io, CellDevices& devices, const ControllerOptions& options);
  ~Controller() override;
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;

  /// Opens the journal, restores the open batch (Held if it was running), activates the devices
  /// and reconciles with them; false with `error` when the journal cannot be opened.
  bool open(std::string& error);
  /// Stops timers and drivers and closes the journal (the batch stays as journalled).
  void close();

  nlohmann::json status() const override;
  nlohmann::json devices() const override;
  nlohmann::json prompts() const override;
  ApiOutcome submit(const nlohmann::json& request) override;
  ApiOutcome command(const std::string& name) override;
  ApiOutcome confirm(const std::string& prompt_id, const std::string& answer) override;
  std::string metrics() const override;
  std::uint64_t subscribe(std::function<void(const nlohmann::json&)> on_event) override;
  void unsubscribe(std::uint64_t subscription) override;

  /// The live batch (null when none), for tests and the dashboard.
  const Batch* batch() const { return batch_ ? &*batch_ : nullptr; }
  /// True once start-up (activation and reconciliation) has finished.
  bool ready() const { return ready_; }
  /// The cell clock.
  const CellClock& clock() const { return clock_; }
  /// The journal's counters.
  JournalStats journal_stats() const { return journal_.stats(); }

 private:
  // A probe reports (finished, error); poll_until repeats it every kPollWallS until finished.
  using Probe = std::function<void(std::function<void(bool, const std::string&)>)>;
  static constexpr double kPollWallS = 0.1;      // wall seconds between reconcile polls
  static constexpr double kHomeAllowanceS = 10;  // homing time allowed in the tray plan, s

  // start-up and events (controller_recovery.cpp)
  void restore_batch();
  void activate_devices();
  void after_activation();
  void on_device_event(const drivers::DeviceEvent& event);
  void reconcile(std::function<void(const std::string&)> done);
  void poll_until(Probe probe, int attempts_left, ChainNext next);
  ChainStep wait_dispenser_quiet();
  ChainStep settle_journalled_shots();
  ChainStep clear_dispenser_alarms(bool watchdog_only);
  ChainStep wait_table_still();
  ChainStep settle_journalled_rocks();
  ChainStep ready_table();
  void ready_table_from(const drivers::TiltStatus& table, ChainNext next);
  ChainStep ready_printer();
  ChainStep check_resin();
  void mark_prints_interrupted();
  void begin_starting();
  void begin_unhold();
  void begin_abort(bool estop);
  void scrap_poured(const std::string& why);
  void begin_reset();

  // the flow in Execute (controller_flow.cpp)
  void schedule_pump();
  void pump();
  bool busy() const;
  int needed_now() const;
  void advance_printing();
  void open_bed_clear_prompt(int slot);
  void start_print(int slot);
  void on_print_done(std::int64_t support_id, int slot, std::error_code ec,
                     const std::string& why = "");
  void advance_tray(Tray& tray);
  void begin_cycle(Tray& tray);
  bool has_open_prompt(PromptKind kind, int tray, std::int64_t replica_id = 0) const;
  void open_cycle_prompt(Tray& tray);
  void open_demold_prompts(Tray& tray);
  Replica* cycle_replica(Tray& tray, int slot);
  void pour_step(Tray& tray);
  bool dispenser_ready_for_shot();
  void purge_mixer();
  void pour_new(Tray& tray, int slot);
  void issue_shot(int tray_index, std::uint32_t shot_id);
  void on_shot_done(int tray_index, std::uint32_t shot_id, std::error_code ec,
                    const drivers::ShotResult& result);
  void settle_shot(Shot& shot, double dispensed_ml, double now_s, const std::string& why);
  void rock_step(Tray& tray);
  void home_table(int tray_index);
  void on_rock_done(int tray_index, std::error_code ec);
  void complete_rock(Tray& tray);
  void cure_step(Tray& tray);
  void wake_tray_at(int tray_index, double cell_s);
  void check_complete();

  // state, journal, prompts (controller.cpp)
  void resume_clock(const LoadedCell& loaded);
  void persist(Journal::Work work, std::function<void()> then = nullptr);
  void set_state(PackmlState state, const std::string& reason = "");
  void suspend_for(PromptKind kind, const std::string& text);
  void pause_print();
  void finish_acting_state();
  void open_prompt(Prompt prompt);
  void answer_prompt(Prompt& prompt, const std::string& answer);
  void schedule_auto_answer(const Prompt& prompt);
  void refill_reservoirs();
  void at(double cell_s, std::function<void()> fn);
  void emit(nlohmann::json event);
  nlohmann::json prompt_json(const Prompt& prompt) const;
  nlohmann::json batch_json() const;
  double planned_finish() const;
  DryRunOptions plan_options(const Job& job) const;  // the dry run of this cell and operator
  void create_batch(const Job& job, int target, int molds);
  void release_supports(std::int64_t batch_id);

  boost::asio::io_context& io_;
  CellDevices& devices_;
  ControllerOptions options_;
  Journal journal_;
  CellClock clock_;
  std::optional<Batch> batch_;
  std::vector<Support> inventory_;
  std::vector<std::int64_t> inventory_batch_;  // batch holding each support, 0 = free
  std::uint32_t next_shot_id_ = 1;
  std::int64_t next_replica_id_ = 1;
  std::int64_t next_prompt_id_ = 1;
  std::int64_t next_support_id_ = 1;
  std::int64_t next_batch_id_ = 1;
  double last_dispense_s_ = -1;  // cell time resin last went through the mixer
  bool ready_ = false;
  bool recovering_ = false;
  bool pump_posted_ = false;
  bool acting_ = false;  // a start / unhold / reset / recovery sequence is running
  std::string acting_what_;
  bool journal_failed_ = false;
  int inflight_ = 0;  // journal writes and device operations running
  bool print_running_ = false;
  bool bed_dirty_ = false;  // a print is on the printer's bed (journalled)
  bool print_paused_ = false;
  int table_owner_ = -1;  // tray on the table (pouring or rocking), -1 = free
  bool dispenser_busy_ = false;
  std::set<int> busy_trays_;
  std::set<std::uint32_t> shots_in_flight_;
  std::map<int, double> wakes_;  // tray -> cell time of its armed wake-up
  std::set<std::shared_ptr<boost::asio::steady_timer>> timers_;
  std::map<std::uint64_t, std::function<void(const nlohmann::json&)>> subscribers_;
  std::uint64_t next_subscription_ = 1;
  std::map<std::string, std::uint64_t> link_errors_;
  mutable std::optional<SupportEstimate> support_estimate_;  // support.gcode's slicer comments
  mutable std::optional<std::pair<std::tuple<std::int64_t, int, int, int>, double>> finish_cache_;
  std::shared_ptr<bool> alive_ = std::make_shared<bool>(true);
};

}  // namespace flexcast::cell
