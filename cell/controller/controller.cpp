// The controller's state, journal plumbing, prompts and the CellApi (what the HTTP API serves).
#include "cell/controller/controller.h"
#include "drivers/dispenser/volume_text.h"

#include <boost/asio/post.hpp>
#include <cmath>
#include <sstream>

#include "cell/batch/dry_run.h"
#include "cell/batch/schedule.h"

namespace flexcast::cell {

Controller::Controller(boost::asio::io_context& io, CellDevices& devices,
                       const ControllerOptions& options)
    : io_(io), devices_(devices), options_(options), journal_(io) {}

Controller::~Controller() {
  close();
}

bool Controller::open(std::string& error) {
  if (!journal_.open(options_.config.journal_path(), journal_schema())) {
    error = journal_.error();
    return false;
  }
  LoadedCell loaded;
  if (!journal_.read_now([&](Db& db) { load_cell(db, loaded); })) {
    error = journal_.error();
    return false;
  }
  resume_clock(loaded);
  next_shot_id_ = loaded.max_shot_id + 1;
  next_replica_id_ = loaded.max_replica_id + 1;
  next_prompt_id_ = loaded.max_prompt_id + 1;
  next_support_id_ = loaded.max_support_id + 1;
  next_batch_id_ = loaded.max_batch_id + 1;
  bed_dirty_ = loaded.bed_dirty;
  inventory_ = loaded.supports;
  inventory_batch_ = loaded.support_batch;
  batch_ = loaded.batch;
  if (batch_) restore_batch();
  activate_devices();
  return true;
}

void Controller::resume_clock(const LoadedCell& loaded) {
  ClockMark mark = loaded.clock_mark;
  if (mark.time_scale <= 0 && loaded.epoch_unix_s > 0)  // a journal from before clock marks
    mark = {loaded.epoch_unix_s, 0, options_.config.time_scale};
  const double unix_now = CellClock::unix_now_s();
  const double resumed = mark.time_scale > 0 ? resume_cell_s(mark, unix_now) : 0;
  clock_ = CellClock(resumed, options_.config.time_scale);
  journal_.read_now(save_clock_mark(clock_.mark()));
  if (mark.time_scale <= 0) return;
  std::ostringstream note;
  note << "cell time resumes at " << resumed << " s (journal mark " << mark.cell_s << " s at scale "
       << mark.time_scale << "), now at scale " << options_.config.time_scale
       << (unix_now < mark.unix_s ? "; the system clock was set back since the mark" : "");
  emit({{"type", "clock"}, {"detail", note.str()}});
  if (loaded.batch) persist(log_step(loaded.batch->id, "clock", note.str(), resumed));
}

void Controller::restore_batch() {
  Batch& b = *batch_;
  for (const auto& [id, shot] : b.shots)
    if (shot.finished_s > last_dispense_s_) last_dispense_s_ = shot.finished_s;
  for (const Tray& t : b.trays)
    if (t.phase == TrayPhase::kPour || t.phase == TrayPhase::kRock) table_owner_ = t.index;
  const PackmlState was = b.state;
  if (is_active(was)) {
    recovering_ = true;
    b.state = PackmlState::kHeld;
    b.hold_reason = std::string("celld restarted while the batch was ") + to_string(was) +
                    "; reconciled with the devices, unhold to continue";
  } else if (was == PackmlState::kAborting) {
    b.state = PackmlState::kAborted;
  } else if (was == PackmlState::kStopping) {
    b.state = PackmlState::kStopped;
  }
  persist(all_of({save_batch(b), log_step(b.id, "restart",
                                          std::string("journal found the batch ") + to_string(was),
                                          clock_.now_s())}));
}

void Controller::close() {
  *alive_ = false;
  alive_ = std::make_shared<bool>(true);
  for (auto& timer : timers_) timer->cancel();
  timers_.clear();
  journal_.close();
}

void Controller::persist(Journal::Work work, std::function<void()> then) {
  ++inflight_;
  // Every write carries the clock's mark, where a restarted celld resumes (cell_clock.h).
  Journal::Work marked = [work = std::move(work), mark = clock_.mark()](Db& db) {
    work(db);
    save_clock_mark(mark)(db);
  };
  journal_.write(std::move(marked), [this, then = std::move(then),
                                     alive = std::weak_ptr<bool>(alive_)](std::error_code ec) {
    if (alive.expired()) return;
    --inflight_;
    if (ec) {
      journal_failed_ = true;
      emit({{"type", "journal_error"}, {"error", journal_.error()}});
      suspend_for(PromptKind::kFault, "journal: a write failed (" + journal_.error() +
                                          "); nothing more runs until celld is restarted");
    } else if (then) {
      then();
    }
    schedule_pump();
  });
}

void Controller::set_state(PackmlState state, const std::string& reason) {
  if (!batch_) return;
  Batch& b = *batch_;
  if (b.state == state && b.hold_reason == reason) return;
  b.state = state;
  b.hold_reason = reason;
  if ((state == PackmlState::kExecute || state == PackmlState::kStarting) && b.started_s < 0)
    b.started_s = clock_.now_s();
  if (state == PackmlState::kStopped || state == PackmlState::kAborted ||
      state == PackmlState::kComplete) {
    if (b.finished_s < 0) b.finished_s = clock_.now_s();
  }
  persist(save_batch(b));
  emit({{"type", "state"}, {"state", to_string(state)}, {"reason", reason}});
  schedule_pump();
}

void Controller::suspend_for(PromptKind kind, const std::string& text) {
  if (!batch_) return;
  Batch& b = *batch_;
  if (b.state == PackmlState::kStopping || b.state == PackmlState::kStopped ||
      b.state == PackmlState::kAborting || b.state == PackmlState::kAborted ||
      b.state == PackmlState::kComplete || b.state == PackmlState::kIdle) {
    return;
  }
  for (const auto& [id, p] : b.prompts)
    if (p.open && p.kind == kind && p.text == text) return;
  if (b.state == PackmlState::kExecute || b.state == PackmlState::kStarting) {
    pause_print();
    set_state(PackmlState::kSuspending, text);
  } else {
    b.hold_reason = text;
    persist(save_batch(b));
  }
  Prompt prompt;
  prompt.kind = kind;
  prompt.text = text;
  prompt.buttons = {"confirm"};
  open_prompt(prompt);
}

void Controller::pause_print() {
  if (print_running_ && !print_paused_ && devices_.printer().pause() == drivers::ReturnType::kOk) {
    print_paused_ = true;
  }
}

void Controller::finish_acting_state() {
  if (!batch_ || busy()) return;
  const PackmlState s = batch_->state;
  if (s != PackmlState::kHolding && s != PackmlState::kSuspending && s != PackmlState::kStopping &&
      s != PackmlState::kAborting) {
    return;
  }
  set_state(*state_complete(s), batch_->hold_reason);
}

void Controller::open_prompt(Prompt prompt) {
  if (!batch_) return;
  prompt.id = next_prompt_id_++;
  prompt.open = true;
  prompt.created_s = clock_.now_s();
  batch_->prompts[prompt.id] = prompt;
  persist(save_prompt(batch_->id, prompt));
  emit({{"type", "prompt"}, {"prompt", prompt_json(prompt)}});
  schedule_auto_answer(prompt);
}

ApiOutcome Controller::confirm(const std::string& prompt_id, const std::string& answer) {
  if (!batch_) return {409, "", "no batch", {}};
  std::int64_t id = 0;
  try {
    std::size_t used = 0;
    id = std::stoll(prompt_id, &used);
    if (used != prompt_id.size()) throw std::invalid_argument("trailing");
  } catch (const std::exception&) {
    return {400, "id", "prompt id must be a number, got '" + prompt_id + "'", {}};
  }
  auto it = batch_->prompts.find(id);
  if (it == batch_->prompts.end()) return {404, "id", "no prompt " + prompt_id, {}};
  Prompt& prompt = it->second;
  if (!prompt.open) return {409, "id", "prompt " + prompt_id + " was answered already", {}};
  if (std::find(prompt.buttons.begin(), prompt.buttons.end(), answer) == prompt.buttons.end()) {
    std::string allowed;
    for (const std::string& b : prompt.buttons) allowed += (allowed.empty() ? "" : ", ") + b;
    return {
        400, "answer", "prompt " + prompt_id + " takes " + allowed + ", got '" + answer + "'", {}};
  }
  answer_prompt(prompt, answer);
  return {200, "", "", prompt_json(prompt)};
}

void Controller::answer_prompt(Prompt& prompt, const std::string& answer) {
  Batch& b = *batch_;
  prompt.open = false;
  prompt.answer = answer;
  prompt.answered_s = clock_.now_s();
  std::vector<Journal::Work> works{save_prompt(b.id, prompt)};
  if (prompt.kind == PromptKind::kDemold) {
    Replica& r = b.replicas.at(prompt.replica_id);
    r.state = answer == "good" ? ReplicaState::kGood : ReplicaState::kFaulty;
    works.push_back(save_replica(b.id, r));
  } else if (prompt.kind == PromptKind::kPrepare && prompt.tray >= 0) {
    Tray& t = b.trays.at(prompt.tray);
    if (t.phase == TrayPhase::kPrepare) t.phase = TrayPhase::kPour;
    works.push_back(save_tray(b.id, t));
  } else if (prompt.kind == PromptKind::kRefill) {
    refill_reservoirs();
  } else if (prompt.kind == PromptKind::kBedClear) {
    bed_dirty_ = false;
    works.push_back(save_bed_dirty(false));
  } else if (prompt.kind == PromptKind::kMoldChange) {
    for (int slot : prompt.molds) {
      b.molds[slot].casts = 0;
      b.molds[slot].generation += 1;
      works.push_back(save_mold(b.id, b.molds[slot]));
    }
  }
  persist(all_of(std::move(works)));
  emit({{"type", "prompt_answered"}, {"id", prompt.id}, {"answer", answer}});
  if (prompt.kind == PromptKind::kMoldChange && prompt.tray >= 0) {
    // The new molds are fitted: pump() opens the tray's prepare prompt as usual.
    Tray& t = b.trays.at(prompt.tray);
    if (t.phase == TrayPhase::kMoldChange) {
      t.phase = TrayPhase::kPrepare;
      persist(save_tray(b.id, t));
    }
  }
  schedule_pump();
}

void Controller::refill_reservoirs() {
  // The operator filled both reservoirs: the dispenser is told how much went in (to capacity).
  const drivers::DispenserStatus s = devices_.dispenser().read();
  const std::pair<drivers::ResinPart, double> parts[] = {
      {drivers::ResinPart::kA, s.reservoir_capacity_ml - s.reservoir_a_ml},
      {drivers::ResinPart::kB, s.reservoir_capacity_ml - s.reservoir_b_ml}};
  for (const auto& [part, volume] : parts) {
    if (!(volume > 0)) continue;
    const std::string name = part == drivers::ResinPart::kA ? "A" : "B";
    persist(log_step(batch_->id, "refill", name + " +" + drivers::ml_text(volume), clock_.now_s()),
            [this, part = part, volume = volume, name] {
              ++inflight_;
              devices_.dispenser().refill(
                  part, volume,
                  [this, name, alive = std::weak_ptr<bool>(alive_)](std::error_code ec) {
                    if (alive.expired()) return;
                    --inflight_;
                    if (ec)
                      emit({{"type", "refill_failed"}, {"part", name}, {"error", ec.message()}});
                    devices_.dispenser().refresh(
                        [](std::error_code, const drivers::DispenserStatus&) {});
                    schedule_pump();
                  });
            });
  }
}

void Controller::schedule_auto_answer(const Prompt& prompt) {
  if (!options_.auto_operator) return;
  if (prompt.kind != PromptKind::kPrepare && prompt.kind != PromptKind::kDemold &&
      prompt.kind != PromptKind::kMoldChange && prompt.kind != PromptKind::kBedClear) {
    return;  // faults and refills need a person (and unhold)
  }
  at(prompt.created_s + options_.auto_operator->delay_s, [this, id = prompt.id] {
    if (!batch_) return;
    auto it = batch_->prompts.find(id);
    if (it == batch_->prompts.end() || !it->second.open) return;
    std::string answer = "confirm";
    if (it->second.kind == PromptKind::kDemold) {
      int judged = 0;
      for (const auto& [pid, p] : batch_->prompts)
        if (p.kind == PromptKind::kDemold && !p.open) ++judged;
      answer = auto_faulty(judged, options_.auto_operator->faulty_fraction) ? "faulty" : "good";
    }
    answer_prompt(it->second, answer);
  });
}

void Controller::at(double cell_s, std::function<void()> fn) {
  auto timer = std::make_shared<boost::asio::steady_timer>(io_, clock_.wall_until(cell_s));
  timers_.insert(timer);
  timer->async_wait([this, timer, fn = std::move(fn),
                     alive = std::weak_ptr<bool>(alive_)](boost::system::error_code ec) {
    if (alive.expired()) return;
    timers_.erase(timer);
    if (!ec) fn();
  });
}

void Controller::emit(nlohmann::json event) {
  event["time_s"] = clock_.now_s();
  for (auto& [id, subscriber] : std::map(subscribers_)) subscriber(event);
}

std::uint64_t Controller::subscribe(std::function<void(const nlohmann::json&)> on_event) {
  subscribers_[next_subscription_] = std::move(on_event);
  return next_subscription_++;
}

void Controller::unsubscribe(std::uint64_t subscription) {
  subscribers_.erase(subscription);
}

// ---------------------------------------------------------------- documents

nlohmann::json Controller::prompt_json(const Prompt& p) const {
  std::vector<int> molds;
  for (int slot : p.molds) molds.push_back(slot + 1);
  nlohmann::json j = {{"id", std::to_string(p.id)},
                      {"kind", to_string(p.kind)},
                      {"text", p.text},
                      {"molds", molds},
                      {"buttons", p.buttons},
                      {"open", p.open},
                      {"created_s", p.created_s}};
  if (!p.open) j["answer"] = p.answer;
  return j;
}

DryRunOptions Controller::plan_options(const Job& job) const {
  DryRunOptions o = dry_run_options(options_.config);
  o.home_s = kHomeAllowanceS;
  o.host_latency_s = kHostLatencyWallS * clock_.time_scale();
  if (options_.auto_operator) {
    o.one_operator = false;
    o.faulty_fraction = options_.auto_operator->faulty_fraction;
    o.operator_timing.prepare_s = options_.auto_operator->delay_s;
    o.operator_timing.demold_s = options_.auto_operator->delay_s;
    o.operator_timing.mold_change_s = options_.auto_operator->delay_s;
    o.operator_timing.bed_clear_s = options_.auto_operator->delay_s;
  }
  if (!support_estimate_) {
    std::string error;
    support_estimate_ = read_support_estimate(job.support_gcode, error);
  }
  return o;
}

double Controller::planned_finish() const {
  const Batch& b = *batch_;
  if (b.finished_s >= 0) return b.finished_s;
  const int remaining = b.target - b.count(ReplicaState::kGood);
  int supports = 0;
  for (const Mold& m : b.molds) supports += m.support_id != 0 ? 1 : 0;
  const std::tuple<std::int64_t, int, int, int> key{b.id, remaining, supports,
                                                    static_cast<int>(b.state)};
  if (finish_cache_ && finish_cache_->first == key) return finish_cache_->second;
  // The dry run's discrete-event model of this flow (batch/dry_run.h), from the state now.
  DryRunOptions o = plan_options(b.job);
  o.supports_in_stock = supports;
  o.molds_per_tray = b.trays.empty() ? 0 : static_cast<int>(b.trays.front().slots.size());
  o.bed_dirty = bed_dirty_;
  double finish = planned_finish_s(b, options_.config, clock_.now_s());
  if (remaining <= 0) {
    finish = clock_.now_s();
  } else {
    const DryRunResult plan = run_dry_run(b.job, *support_estimate_, remaining, b.mold_count, o);
    if (plan.error.empty()) finish = clock_.now_s() + plan.makespan_s;
  }
  finish_cache_ = std::make_pair(key, finish);
  return finish;
}

nlohmann::json Controller::batch_json() const {
  if (!batch_) return nullptr;
  const Batch& b = *batch_;
  int shots = 0;
  double resin_ml = 0;
  for (const auto& [id, s] : b.shots) {
    if (s.state == ShotState::kDone || s.state == ShotState::kShort) ++shots;
    resin_ml += s.dispensed_ml;
  }
  nlohmann::json trays = nlohmann::json::array();
  for (const Tray& t : b.trays) {
    std::vector<int> molds;
    for (int slot : t.slots) molds.push_back(slot + 1);
    trays.push_back({{"index", t.index + 1},
                     {"molds", molds},
                     {"phase", to_string(t.phase)},
                     {"cycle", t.cycle}});
  }
  int supports = 0;
  for (const Mold& m : b.molds)
    if (m.support_id != 0) ++supports;
  return {{"id", b.id},
          {"job_dir", b.job.dir},
          {"target", b.target},
          {"good", b.count(ReplicaState::kGood)},
          {"faulty", b.count(ReplicaState::kFaulty)},
          {"scrapped", b.count(ReplicaState::kScrapped)},
          {"in_progress", b.in_progress()},
          {"shots", shots},
          {"resin_ml", resin_ml},
          {"molds", b.mold_count},
          {"supports_ready", supports},
          {"trays", trays},
          {"created_s", b.created_s},
          {"started_s", b.started_s},
          {"finished_s", b.finished_s},
          {"planned_finish_s", planned_finish()}};
}

nlohmann::json Controller::status() const {
  nlohmann::json j = {{"state", batch_ ? to_string(batch_->state) : "Idle"},
                      {"ready", ready_},
                      {"time_s", clock_.now_s()},
                      {"time_scale", clock_.time_scale()},
                      {"batch", batch_json()}};
  if (batch_) j["reason"] = batch_->hold_reason;
  int open = 0;
  if (batch_)
    for (const auto& [id, p] : batch_->prompts) open += p.open ? 1 : 0;
  j["open_prompts"] = open;
  return j;
}

nlohmann::json Controller::prompts() const {
  nlohmann::json list = nlohmann::json::array();
  if (!batch_) return list;
  for (const auto& [id, p] : batch_->prompts)
    if (p.open) list.push_back(prompt_json(p));
  return list;
}

nlohmann::json Controller::devices() const {
  const drivers::PrinterStatus p = devices_.printer().read();
  nlohmann::json printer = {{"state", to_string(p.state)},
                            {"last_error", p.last_error},
                            {"lines_sent", p.link.lines_sent},
                            {"resend_requests", p.link.resend_requests},
                            {"timeouts", p.link.timeouts}};
  if (p.temperatures.valid) {
    printer["hotend_c"] = p.temperatures.hotend_c;
    printer["bed_c"] = p.temperatures.bed_c;
  }
  if (p.job) printer["job_percent"] = p.job->percent;
  const drivers::DispenserStatus d = devices_.dispenser().read();
  const nlohmann::json dispenser = {
      {"state", to_string(d.state)},        {"alarms", d.alarms},
      {"last_shot_id", d.last_shot_id},     {"shot_counter", d.shot_counter},
      {"total_a_ml", d.total_a_ml},         {"total_b_ml", d.total_b_ml},
      {"reservoir_a_ml", d.reservoir_a_ml}, {"reservoir_b_ml", d.reservoir_b_ml},
      {"pressure_bar", d.pressure_bar}};
  const drivers::TiltStatus t = devices_.tilt().read();
  const nlohmann::json tilt = {{"state", to_string(t.state)},
                               {"homed", t.homed},
                               {"angle_deg", t.angle_deg},
                               {"move_counter", t.move_counter},
                               {"fault_code", t.fault_code}};
  return {{"printer", printer}, {"dispenser", dispenser}, {"tilt", tilt}};
}

std::string Controller::metrics() const {
  std::ostringstream m;
  const std::string state = batch_ ? to_string(batch_->state) : "Idle";
  m << "# HELP celld_state PackML state of the batch (1 = current)\n# TYPE celld_state gauge\n";
  for (int s = 0; s <= static_cast<int>(PackmlState::kComplete); ++s) {
    const char* name = to_string(static_cast<PackmlState>(s));
    m << "celld_state{state=\"" << name << "\"} " << (state == name ? 1 : 0) << "\n";
  }
  m << "# HELP celld_replicas Replicas of the batch by outcome\n# TYPE celld_replicas gauge\n";
  const ReplicaState states[] = {ReplicaState::kPouring, ReplicaState::kPoured, ReplicaState::kGood,
                                 ReplicaState::kFaulty, ReplicaState::kScrapped};
  for (ReplicaState s : states)
    m << "celld_replicas{state=\"" << to_string(s) << "\"} " << (batch_ ? batch_->count(s) : 0)
      << "\n";
  double a = 0, b = 0;
  int shots = 0;
  if (batch_) {
    const CastingRecipe& r = batch_->job.recipe;
    for (const auto& [id, s] : batch_->shots) {
      if (s.state != ShotState::kDone && s.state != ShotState::kShort) continue;
      ++shots;
      a += s.dispensed_ml * r.ratio_a / (r.ratio_a + r.ratio_b);
      b += s.dispensed_ml * r.ratio_b / (r.ratio_a + r.ratio_b);
    }
  }
  m << "# HELP celld_shots_total Shots poured in the batch\n# TYPE celld_shots_total counter\n"
    << "celld_shots_total " << shots << "\n";
  m << "# HELP celld_resin_ml_total Resin dispensed in the batch, ml\n# TYPE celld_resin_ml_total "
       "counter\n"
    << "celld_resin_ml_total{component=\"a\"} " << a << "\ncelld_resin_ml_total{component=\"b\"} "
    << b << "\n";
  m << "# HELP celld_device_link_errors_total Link losses seen per device\n"
       "# TYPE celld_device_link_errors_total counter\n";
  for (const char* device : {"printer", "dispenser", "tilt"}) {
    auto it = link_errors_.find(device);
    m << "celld_device_link_errors_total{device=\"" << device << "\"} "
      << (it == link_errors_.end() ? 0 : it->second) << "\n";
  }
  const JournalStats j = journal_.stats();
  m << "# HELP celld_journal_writes_total Journal transactions committed\n"
       "# TYPE celld_journal_writes_total counter\ncelld_journal_writes_total "
    << j.writes << "\n"
    << "# HELP celld_journal_latency_ms Journal queue-to-commit latency, ms\n"
       "# TYPE celld_journal_latency_ms gauge\n"
    << "celld_journal_latency_ms{stat=\"last\"} " << j.last_latency_ms << "\n"
    << "celld_journal_latency_ms{stat=\"max\"} " << j.max_latency_ms << "\n"
    << "celld_journal_latency_ms{stat=\"mean\"} "
    << (j.writes ? j.total_latency_ms / j.writes : 0.0) << "\n";
  return m.str();
}

// ---------------------------------------------------------------- submit and commands

ApiOutcome Controller::submit(const nlohmann::json& request) {
  if (!ready_) return {409, "", "celld is still starting (reconciling with the devices)", {}};
  if (batch_ && batch_->state != PackmlState::kIdle)
    return {
        409, "", std::string("a batch is ") + to_string(batch_->state) + "; reset it first", {}};
  if (!request.is_object()) return {400, "", "the request must be a JSON object", {}};
  if (!request.contains("job_dir") || !request["job_dir"].is_string())
    return {400, "job_dir", "job_dir must be the path of a job folder", {}};
  const int slots = options_.config.molds.slots;
  auto whole = [](const nlohmann::json& j, const char* key, int min, int max) {
    return j.contains(key) && j[key].is_number_integer() && j[key].get<long long>() >= min &&
           j[key].get<long long>() <= max;
  };
  if (!whole(request, "replicas", 1, 1000000))
    return {400, "replicas", "replicas must be a whole number of at least 1", {}};
  if (!whole(request, "molds", 1, slots))
    return {400, "molds", "molds must be a whole number 1.." + std::to_string(slots), {}};
  const JobLoad loaded = load_job(request["job_dir"].get<std::string>());
  if (!loaded.error.empty()) return {400, "job_dir", loaded.error, {}};
  if (batch_) {  // an Idle batch that never started is replaced
    persist(close_batch(batch_->id));
    release_supports(batch_->id);
  }
  create_batch(loaded.job, request["replicas"].get<int>(), request["molds"].get<int>());
  return {202, "", "", batch_json()};
}

void Controller::create_batch(const Job& job, int target, int molds) {
  Batch b;
  b.id = next_batch_id_++;
  b.job = job;
  b.target = target;
  b.mold_count = molds;
  b.created_s = clock_.now_s();
  // A batch is submitted on a set-up cell: its first support prints without a bed-clear prompt.
  bed_dirty_ = false;
  std::vector<Journal::Work> works{save_batch(b), save_bed_dirty(false)};
  for (int slot = 0; slot < molds; ++slot) {
    Mold mold;
    mold.slot = slot;
    // Supports printed before from the same support.gcode are taken from the inventory.
    for (std::size_t i = 0; i < inventory_.size(); ++i) {
      Support& s = inventory_[i];
      if (inventory_batch_[i] != 0 || s.state != SupportState::kPrinted ||
          s.gcode_hash != job.support_hash) {
        continue;
      }
      inventory_batch_[i] = b.id;
      s.slot = slot;
      mold.support_id = s.id;
      works.push_back(save_support(b.id, s));
      break;
    }
    b.molds.push_back(mold);
    works.push_back(save_mold(b.id, mold));
  }
  // The tray size whose plan finishes first (the dry run tries each the pot life allows).
  support_estimate_.reset();
  int in_stock = 0;
  for (const Mold& mold : b.molds) in_stock += mold.support_id != 0 ? 1 : 0;
  DryRunOptions plan = plan_options(job);
  plan.supports_in_stock = in_stock;
  const DryRunResult planned = run_dry_run(job, *support_estimate_, target, molds, plan);
  const int per_tray = planned.error.empty()
                           ? planned.molds_per_tray
                           : molds_per_tray(job.recipe, options_.config.tilt, kHomeAllowanceS);
  for (int first = 0; first < molds; first += per_tray) {
    Tray tray;
    tray.index = static_cast<int>(b.trays.size());
    for (int slot = first; slot < std::min(molds, first + per_tray); ++slot)
      tray.slots.push_back(slot);
    b.trays.push_back(tray);
    works.push_back(save_tray(b.id, tray));
  }
  batch_ = std::move(b);
  finish_cache_.reset();
  persist(all_of(std::move(works)));
  emit({{"type", "batch"}, {"batch", batch_json()}});
}

void Controller::release_supports(std::int64_t batch_id) {
  for (std::size_t i = 0; i < inventory_.size(); ++i) {
    if (inventory_batch_[i] != batch_id) continue;
    inventory_batch_[i] = 0;
    inventory_[i].slot = -1;
  }
}

ApiOutcome Controller::command(const std::string& name) {
  if (!ready_) return {409, "", "celld is still starting (reconciling with the devices)", {}};
  if (name == "estop") {
    begin_abort(true);
    return {202, "", "", status()};
  }
  const std::optional<PackmlCommand> command = parse_command(name);
  if (!command) return {404, "name", "unknown command '" + name + "'", {}};
  if (!batch_) return {409, "", "no batch: submit one first", {}};
  const std::optional<PackmlState> target = command_target(batch_->state, *command);
  if (!target) {
    return {409, "", std::string("cannot ") + name + " in state " + to_string(batch_->state), {}};
  }
  if (acting_ && *command != PackmlCommand::kAbort)
    return {409,
            "",
            std::string("cannot ") + name + " while the cell is busy with " + acting_what_,
            {}};
  if (journal_failed_ && (*command == PackmlCommand::kStart || *command == PackmlCommand::kUnhold))
    return {409, "", "the journal failed; restart celld", {}};
  switch (*command) {
    case PackmlCommand::kStart:
      set_state(PackmlState::kStarting);
      begin_starting();
      break;
    case PackmlCommand::kHold:
      pause_print();
      set_state(PackmlState::kHolding, "held by the operator");
      break;
    case PackmlCommand::kSuspend:
      pause_print();
      set_state(PackmlState::kSuspending, "suspended by the operator");
      break;
    case PackmlCommand::kUnhold:
      begin_unhold();
      break;
    case PackmlCommand::kStop:
      if (print_running_) devices_.printer().abort();
      set_state(PackmlState::kStopping, "stopped by the operator");
      break;
    case PackmlCommand::kAbort:
      begin_abort(false);
      break;
    case PackmlCommand::kReset:
      begin_reset();
      break;
  }
  return {202, "", "", status()};
}

}  // namespace flexcast::cell
