// The batch's flow in Execute: the support printer and each tray's casting cycle, advanced by
// pump() after every completion (see the diagrams in controller.h and batch/batch_model.h).
#include <algorithm>
#include <boost/asio/post.hpp>
#include <cmath>
#include <sstream>

#include "cell/batch/schedule.h"
#include "cell/controller/controller.h"
#include "drivers/dispenser/volume_text.h"
#include "drivers/printer/gcode_job.h"

namespace flexcast::cell {
namespace {

// A shot counts as poured in full when the device reports its volume within 0.5 %.
constexpr double kShotTolerance = 0.005;

std::string slot_list(const std::vector<int>& slots) {
  std::ostringstream text;
  for (std::size_t i = 0; i < slots.size(); ++i) text << (i ? ", " : "") << slots[i] + 1;
  return text.str();
}

}  // namespace

void Controller::schedule_pump() {
  if (pump_posted_) return;
  pump_posted_ = true;
  boost::asio::post(io_, [this, alive = std::weak_ptr<bool>(alive_)] {
    if (alive.expired()) return;
    pump();
  });
}

void Controller::pump() {
  pump_posted_ = false;
  if (!batch_ || !ready_) return;
  if (batch_->state == PackmlState::kExecute && !acting_) {
    advance_printing();
    for (Tray& tray : batch_->trays) advance_tray(tray);
    check_complete();
  }
  if (!acting_) finish_acting_state();
}

bool Controller::busy() const {
  return inflight_ > 0 || (print_running_ && !print_paused_) || !busy_trays_.empty();
}

int Controller::needed_now() const {
  const Batch& b = *batch_;
  int planned = 0;
  for (const Tray& t : b.trays) {
    if (t.phase != TrayPhase::kMoldChange && t.phase != TrayPhase::kPrepare &&
        t.phase != TrayPhase::kPour) {
      continue;
    }
    planned += static_cast<int>(t.cycle_slots.size()) - static_cast<int>(t.replicas.size());
  }
  return b.still_needed() - planned;
}

// ---------------------------------------------------------------- unit procedure 1: supports

void Controller::advance_printing() {
  if (print_running_) return;
  if (devices_.printer().read().state != drivers::PrinterState::kIdle) return;
  for (Mold& mold : batch_->molds) {
    if (mold.support_id != 0) continue;
    // The last print is still on the bed: the operator takes it off first (no ejector).
    if (bed_dirty_ && !options_.config.printer.ejector) return open_bed_clear_prompt(mold.slot);
    start_print(mold.slot);
    return;
  }
}

void Controller::open_bed_clear_prompt(int slot) {
  if (has_open_prompt(PromptKind::kBedClear, -1)) return;
  Prompt prompt;
  prompt.kind = PromptKind::kBedClear;
  prompt.molds = {slot};
  prompt.buttons = {"confirm"};
  prompt.text =
      "printer: take the last print off the bed (and anything left of a stopped one), "
      "then confirm; the support for mold " +
      std::to_string(slot + 1) + " prints next";
  open_prompt(prompt);
}

void Controller::start_print(int slot) {
  Batch& b = *batch_;
  Support support{next_support_id_++, b.job.support_hash, SupportState::kPrinting, slot};
  inventory_.push_back(support);
  inventory_batch_.push_back(b.id);
  print_running_ = true;
  print_paused_ = false;
  bed_dirty_ = true;
  persist(
      all_of({save_support(b.id, support), save_bed_dirty(true),
              log_step(b.id, "print",
                       "support " + std::to_string(support.id) + " for mold " +
                           std::to_string(slot + 1) + " started",
                       clock_.now_s())}),
      [this, id = support.id, slot] {
        if (blocks_new_steps(batch_->state) && batch_->state != PackmlState::kHolding &&
            batch_->state != PackmlState::kSuspending) {
          on_print_done(id, slot, drivers::make_error_code(drivers::DriverError::kAborted));
          return;
        }
        drivers::GcodeLoadResult loaded = drivers::load_gcode_file(batch_->job.support_gcode);
        if (!loaded.error.empty()) {
          on_print_done(id, slot, drivers::make_error_code(drivers::DriverError::kBadArgument),
                        loaded.error);
          return;
        }
        const auto started = devices_.printer().stream(
            std::move(loaded.job), [this, id, slot, alive = std::weak_ptr<bool>(alive_)](
                                       std::error_code ec, const drivers::JobSummary&) {
              if (!alive.expired()) on_print_done(id, slot, ec);
            });
        if (started != drivers::ReturnType::kOk) {
          on_print_done(id, slot, drivers::make_error_code(drivers::DriverError::kNotConnected),
                        "the printer is not ready (" +
                            std::string(to_string(devices_.printer().read().state)) + ")");
          return;
        }
        if (batch_->state == PackmlState::kHolding || batch_->state == PackmlState::kSuspending) {
          if (devices_.printer().pause() == drivers::ReturnType::kOk) print_paused_ = true;
        }
      });
}

void Controller::on_print_done(std::int64_t support_id, int slot, std::error_code ec,
                               const std::string& why) {
  print_running_ = false;
  print_paused_ = false;
  if (!batch_) return;
  Batch& b = *batch_;
  auto it = std::find_if(inventory_.begin(), inventory_.end(),
                         [&](const Support& s) { return s.id == support_id; });
  if (it == inventory_.end()) return;
  std::vector<Journal::Work> works;
  if (!ec) {
    it->state = SupportState::kPrinted;
    b.molds[slot].support_id = support_id;
    works.push_back(save_mold(b.id, b.molds[slot]));
  } else {
    it->state = SupportState::kInterrupted;
  }
  works.push_back(save_support(b.id, *it));
  const std::string detail = "support " + std::to_string(support_id) + " for mold " +
                             std::to_string(slot + 1) +
                             (ec ? " interrupted: " + ec.message() : " printed");
  works.push_back(log_step(b.id, "print", detail, clock_.now_s()));
  persist(all_of(std::move(works)));
  emit({{"type", "print"}, {"support", support_id}, {"mold", slot + 1}, {"ok", !ec}});
  if (ec && b.state != PackmlState::kStopping && b.state != PackmlState::kAborting &&
      b.state != PackmlState::kAborted) {
    std::string reason = why.empty() ? devices_.printer().read().last_error : why;
    suspend_for(PromptKind::kFault,
                "printer: the support print for mold " + std::to_string(slot + 1) + " stopped (" +
                    ec.message() + (reason.empty() ? "" : ": " + reason) +
                    "); it will be printed again. Fix the printer, then unhold");
  }
  schedule_pump();
}

// ---------------------------------------------------------------- unit procedure 2: casting

void Controller::advance_tray(Tray& tray) {
  if (busy_trays_.count(tray.index)) return;
  switch (tray.phase) {
    case TrayPhase::kSupports: {
      const bool all = std::all_of(tray.slots.begin(), tray.slots.end(),
                                   [&](int s) { return batch_->molds[s].support_id != 0; });
      if (all) begin_cycle(tray);
      break;
    }
    case TrayPhase::kMoldChange:
    case TrayPhase::kPrepare:
      open_cycle_prompt(tray);  // its answer moves on
      break;
    case TrayPhase::kPour:
      pour_step(tray);
      break;
    case TrayPhase::kRock:
      rock_step(tray);
      break;
    case TrayPhase::kCure:
      cure_step(tray);
      break;
    case TrayPhase::kDemold: {
      open_demold_prompts(tray);
      const bool judged = std::all_of(tray.replicas.begin(), tray.replicas.end(), [&](auto id) {
        return batch_->replicas.at(id).state != ReplicaState::kPoured;
      });
      if (judged) begin_cycle(tray);
      break;
    }
    case TrayPhase::kIdle:
      if (needed_now() > 0) begin_cycle(tray);
      break;
  }
}

void Controller::begin_cycle(Tray& tray) {
  Batch& b = *batch_;
  const int needed = std::min<int>(needed_now(), static_cast<int>(tray.slots.size()));
  tray.replicas.clear();
  tray.first_pour_s = 0;
  tray.last_pour_s = 0;
  tray.rock_started = false;
  if (needed <= 0) {
    tray.cycle_slots.clear();
    tray.phase = TrayPhase::kIdle;
    persist(save_tray(b.id, tray));
    return;
  }
  ++tray.cycle;
  tray.cycle_slots.assign(tray.slots.begin(), tray.slots.begin() + needed);
  tray.phase = TrayPhase::kPrepare;
  for (int slot : tray.cycle_slots)
    if (b.molds[slot].casts >= options_.config.molds.wear_limit_casts)
      tray.phase = TrayPhase::kMoldChange;
  persist(save_tray(b.id, tray));
  open_cycle_prompt(tray);
}

bool Controller::has_open_prompt(PromptKind kind, int tray, std::int64_t replica_id) const {
  for (const auto& [id, p] : batch_->prompts)
    if (p.open && p.kind == kind && p.tray == tray && p.replica_id == replica_id) return true;
  return false;
}

void Controller::open_cycle_prompt(Tray& tray) {
  // Also the self-repair after a crash between the tray's row and its prompt's row.
  const PromptKind kind =
      tray.phase == TrayPhase::kMoldChange ? PromptKind::kMoldChange : PromptKind::kPrepare;
  if (has_open_prompt(kind, tray.index)) return;
  Prompt prompt;
  prompt.tray = tray.index;
  prompt.buttons = {"confirm"};
  prompt.kind = kind;
  if (kind == PromptKind::kMoldChange) {
    for (int slot : tray.cycle_slots)
      if (batch_->molds[slot].casts >= options_.config.molds.wear_limit_casts)
        prompt.molds.push_back(slot);
    prompt.text = "mold(s) " + slot_list(prompt.molds) + " reached the wear limit of " +
                  std::to_string(options_.config.molds.wear_limit_casts) +
                  " casts: fit a new mold on each support, then confirm";
  } else {
    prompt.molds = tray.cycle_slots;
    prompt.text = "tray " + std::to_string(tray.index + 1) + ", cycle " +
                  std::to_string(tray.cycle) + ": prepare, seal and seat mold(s) " +
                  slot_list(tray.cycle_slots) + " on the tray, then confirm";
  }
  open_prompt(prompt);
}

void Controller::open_demold_prompts(Tray& tray) {
  for (std::int64_t id : tray.replicas) {
    const Replica& r = batch_->replicas.at(id);
    if (r.state != ReplicaState::kPoured || has_open_prompt(PromptKind::kDemold, tray.index, id))
      continue;
    Prompt prompt;
    prompt.kind = PromptKind::kDemold;
    prompt.tray = tray.index;
    prompt.replica_id = id;
    prompt.molds = {r.slot};
    prompt.buttons = {"good", "faulty"};
    prompt.text = "demold replica " + std::to_string(id) + " from mold " +
                  std::to_string(r.slot + 1) + " and mark it good or faulty";
    open_prompt(prompt);
  }
}

Replica* Controller::cycle_replica(Tray& tray, int slot) {
  for (std::int64_t id : tray.replicas) {
    Replica& r = batch_->replicas.at(id);
    if (r.slot == slot && r.cycle == tray.cycle) return &r;
  }
  return nullptr;
}

void Controller::pour_step(Tray& tray) {
  if (table_owner_ != -1 && table_owner_ != tray.index) return;
  if (dispenser_busy_) return;
  for (int slot : tray.cycle_slots) {
    Replica* replica = cycle_replica(tray, slot);
    if (replica && replica->state != ReplicaState::kPouring) continue;
    if (!dispenser_ready_for_shot()) return;
    table_owner_ = tray.index;
    if (needs_purge(last_dispense_s_, clock_.now_s(), batch_->job.recipe)) {
      purge_mixer();
      return;
    }
    if (replica) {
      issue_shot(tray.index, replica->shot_id);  // journalled before a crash, never started
    } else {
      pour_new(tray, slot);
    }
    return;
  }
  tray.phase = TrayPhase::kRock;
  persist(save_tray(batch_->id, tray));
  schedule_pump();
}

bool Controller::dispenser_ready_for_shot() {
  const drivers::DispenserStatus status = devices_.dispenser().read();
  if (status.state == drivers::DispenserState::kOffline) {
    suspend_for(PromptKind::kFault,
                "dispenser: offline (no answer on its Modbus line); check it, then unhold");
    return false;
  }
  if (status.state == drivers::DispenserState::kAlarm) {
    std::string names;
    for (const std::string& a : status.alarms) names += (names.empty() ? "" : ", ") + a;
    suspend_for(PromptKind::kFault, "dispenser alarm: " + names + "; fix the cause, then unhold");
    return false;
  }
  if (status.state != drivers::DispenserState::kIdle) return false;  // still finishing something
  const CastingRecipe& r = batch_->job.recipe;
  const double reserve = options_.config.dispenser.reserve_ml;
  if (status.reservoir_a_ml < r.shot_a_ml() + reserve ||
      status.reservoir_b_ml < r.shot_b_ml() + reserve) {
    std::ostringstream text;
    text.precision(1);
    text << std::fixed << "resin low: A " << status.reservoir_a_ml << " ml, B "
         << status.reservoir_b_ml << " ml left; a shot needs A " << r.shot_a_ml() << " + B "
         << r.shot_b_ml() << " ml (reserve " << reserve
         << " ml each). Refill, confirm, then unhold";
    suspend_for(PromptKind::kRefill, text.str());
    return false;
  }
  return true;
}

void Controller::purge_mixer() {
  Batch& b = *batch_;
  dispenser_busy_ = true;
  const double volume = options_.config.dispenser.purge_volume_ml;
  persist(log_step(b.id, "purge", "mixer idle past the pot life: purge " + drivers::ml_text(volume),
                   clock_.now_s()),
          [this, volume] {
            ++inflight_;
            devices_.dispenser().purge(
                volume, [this, alive = std::weak_ptr<bool>(alive_)](std::error_code ec) {
                  if (alive.expired()) return;
                  --inflight_;
                  dispenser_busy_ = false;
                  if (!ec) last_dispense_s_ = clock_.now_s();
                  persist(log_step(batch_->id, "purge", ec ? "failed: " + ec.message() : "done",
                                   clock_.now_s()));
                  if (ec)
                    suspend_for(PromptKind::kFault,
                                "dispenser: purge failed (" + ec.message() + "); unhold to retry");
                  schedule_pump();
                });
          });
}

void Controller::pour_new(Tray& tray, int slot) {
  Batch& b = *batch_;
  const double now = clock_.now_s();
  Shot shot;
  shot.id = next_shot_id_++;
  shot.volume_ml = b.job.recipe.shot_volume_ml;
  shot.started_s = now;
  Replica replica;
  replica.id = next_replica_id_++;
  replica.slot = slot;
  replica.tray = tray.index;
  replica.cycle = tray.cycle;
  replica.shot_id = shot.id;
  shot.replica_id = replica.id;
  b.replicas[replica.id] = replica;
  b.shots[shot.id] = shot;
  tray.replicas.push_back(replica.id);
  if (tray.first_pour_s == 0) tray.first_pour_s = now;
  // Claimed now, so nothing else pours while the journal commits the shot.
  dispenser_busy_ = true;
  busy_trays_.insert(tray.index);
  persist(all_of({save_replica(b.id, replica), save_shot(b.id, shot), save_tray(b.id, tray)}),
          [this, tray_index = tray.index, id = shot.id] {
            dispenser_busy_ = false;
            busy_trays_.erase(tray_index);
            issue_shot(tray_index, id);
          });
}

void Controller::issue_shot(int tray_index, std::uint32_t shot_id) {
  Batch& b = *batch_;
  if (b.state == PackmlState::kAborting || b.state == PackmlState::kAborted) return;
  const CastingRecipe& r = b.job.recipe;
  drivers::ShotRequest request;
  request.shot_id = shot_id;
  request.volume_ml = b.shots.at(shot_id).volume_ml;
  request.ratio_a = r.ratio_a;
  request.ratio_b = r.ratio_b;
  request.flow_ml_per_s = r.flow_ml_s;
  dispenser_busy_ = true;
  busy_trays_.insert(tray_index);
  shots_in_flight_.insert(shot_id);
  ++inflight_;
  devices_.dispenser().shot(request,
                            [this, tray_index, shot_id, alive = std::weak_ptr<bool>(alive_)](
                                std::error_code ec, const drivers::ShotResult& result) {
                              if (alive.expired()) return;
                              --inflight_;
                              dispenser_busy_ = false;
                              busy_trays_.erase(tray_index);
                              shots_in_flight_.erase(shot_id);
                              on_shot_done(tray_index, shot_id, ec, result);
                            });
}

void Controller::on_shot_done(int tray_index, std::uint32_t shot_id, std::error_code ec,
                              const drivers::ShotResult& result) {
  if (!batch_) return;
  Batch& b = *batch_;
  Shot& shot = b.shots.at(shot_id);
  Replica& replica = b.replicas.at(shot.replica_id);
  Tray& tray = b.trays.at(tray_index);
  using drivers::DriverError;
  if (ec == drivers::make_error_code(DriverError::kNotEnoughResin)) {
    // Refused before anything was written: the same id is poured after the refill.
    suspend_for(PromptKind::kRefill, "resin low: the dispenser refused shot " +
                                         std::to_string(shot_id) + " (" + result.message +
                                         "). Refill, confirm, then unhold");
    schedule_pump();
    return;
  }
  if (ec == drivers::make_error_code(DriverError::kShotIdUsed)) {
    // Another host used ids past ours: the replica gets a fresh id above the device's.
    next_shot_id_ = std::max(next_shot_id_, result.device_last_shot_id + 1);
    shot.state = ShotState::kNotStarted;
    Shot fresh = shot;
    fresh.id = next_shot_id_++;
    fresh.state = ShotState::kJournalled;
    b.shots[fresh.id] = fresh;
    replica.shot_id = fresh.id;
    persist(
        all_of({save_shot(b.id, shot), save_shot(b.id, fresh), save_replica(b.id, replica),
                log_step(b.id, "shot",
                         "id " + std::to_string(shot_id) +
                             " used on the device; "
                             "replica " +
                             std::to_string(replica.id) + " gets id " + std::to_string(fresh.id),
                         clock_.now_s())}));
    schedule_pump();
    return;
  }
  const bool ended = !ec || ec == drivers::make_error_code(DriverError::kDeviceAlarm) ||
                     ec == drivers::make_error_code(DriverError::kShortShot) ||
                     ec == drivers::make_error_code(DriverError::kAborted);
  if (!ended) {
    // Timeout or lost link: the shot may or may not have run; unhold reconciles it by its id.
    suspend_for(PromptKind::kFault, "dispenser: shot " + std::to_string(shot_id) +
                                        " did not report (" + ec.message() +
                                        "); unhold checks it against the device");
    schedule_pump();
    return;
  }
  std::string why;
  if (ec) why = ec.message() + (result.message.empty() ? "" : ": " + result.message);
  settle_shot(shot, result.dispensed_ml, clock_.now_s(), why);
  b.molds[replica.slot].casts += 1;
  persist(all_of({save_shot(b.id, shot), save_replica(b.id, replica), save_tray(b.id, tray),
                  save_mold(b.id, b.molds[replica.slot])}));
  if (ec && ec != drivers::make_error_code(DriverError::kAborted)) {
    std::string names;
    for (const std::string& a : result.alarms) names += (names.empty() ? "" : ", ") + a;
    suspend_for(PromptKind::kFault, "dispenser: shot " + std::to_string(shot_id) + " cut short (" +
                                        (names.empty() ? why : names) +
                                        "): its replica is scrapped; fix the cause, then unhold");
  }
  schedule_pump();
}

void Controller::settle_shot(Shot& shot, double dispensed_ml, double now_s,
                             const std::string& why) {
  Batch& b = *batch_;
  Replica& replica = b.replicas.at(shot.replica_id);
  shot.dispensed_ml = dispensed_ml;
  shot.finished_s = now_s;
  last_dispense_s_ = now_s;
  const bool full = std::abs(dispensed_ml - shot.volume_ml) <= kShotTolerance * shot.volume_ml;
  // An abort or e-stop that scrapped the replica while its shot ran wins: the shot's volume is
  // recorded, the replica stays scrapped.
  const bool scrapped_meanwhile = replica.state == ReplicaState::kScrapped;
  shot.state = full ? ShotState::kDone : ShotState::kShort;
  if (full && !scrapped_meanwhile) {
    replica.state = ReplicaState::kPoured;
    replica.poured_s = now_s;
    Tray& tray = b.trays.at(replica.tray);
    tray.last_pour_s = std::max(tray.last_pour_s, now_s);
  } else if (!full && !scrapped_meanwhile) {
    replica.state = ReplicaState::kScrapped;
    std::ostringstream note;
    note.precision(2);
    note << std::fixed << "shot " << shot.id << " cut short: " << dispensed_ml << " of "
         << shot.volume_ml << " ml" << (why.empty() ? "" : " (" + why + ")");
    replica.note = note.str();
  }
  emit({{"type", "shot"},
        {"shot_id", shot.id},
        {"state", to_string(shot.state)},
        {"dispensed_ml", dispensed_ml},
        {"replica", replica.id},
        {"mold", replica.slot + 1}});
}

void Controller::rock_step(Tray& tray) {
  Batch& b = *batch_;
  const drivers::TiltStatus table = devices_.tilt().read();
  if (table.state == drivers::TiltState::kFault || table.state == drivers::TiltState::kEstopped ||
      table.state == drivers::TiltState::kOffline) {
    suspend_for(PromptKind::kFault, std::string("tilt table: ") + to_string(table.state) +
                                        "; fix it, then unhold (it is cleared and homed)");
    return;
  }
  table_owner_ = tray.index;
  if (!table.homed) {
    home_table(tray.index);
    return;
  }
  const double now = clock_.now_s();
  // The command reaches the table after a journal commit and a Modbus write or two.
  const double latency_s = kHostLatencyWallS * clock_.time_scale();
  const RockPlan plan =
      plan_rock(b.job.recipe, options_.config.tilt, tray.first_pour_s, now, latency_s);
  if (plan.start_s > now + 1e-6) {
    wake_tray_at(tray.index, plan.start_s);
    return;
  }
  tray.rock_started = true;
  tray.rock_counter_before = table.move_counter;
  std::ostringstream detail;
  detail << "tray " << tray.index + 1 << " cycle " << tray.cycle << ": " << plan.program.cycles
         << " cycles of " << plan.program.period_s << " s at " << plan.program.amplitude_deg
         << " deg, ends " << plan.end_s << " s, deadline " << plan.deadline_s << " s"
         << (plan.shortened ? " (shortened to meet 80 % of the pot life)" : "")
         << (plan.late ? " (late)" : "");
  busy_trays_.insert(tray.index);
  persist(all_of({save_tray(b.id, tray), log_step(b.id, "rock", detail.str(), now)}),
          [this, tray_index = tray.index, program = plan.program] {
            ++inflight_;
            devices_.tilt().rock(program, [this, tray_index, alive = std::weak_ptr<bool>(alive_)](
                                              std::error_code ec) {
              if (alive.expired()) return;
              --inflight_;
              busy_trays_.erase(tray_index);
              on_rock_done(tray_index, ec);
            });
          });
}

void Controller::home_table(int tray_index) {
  busy_trays_.insert(tray_index);
  persist(log_step(batch_->id, "home", "tilt table homed before the rock", clock_.now_s()),
          [this, tray_index] {
            ++inflight_;
            devices_.tilt().home([this, tray_index,
                                  alive = std::weak_ptr<bool>(alive_)](std::error_code ec) {
              if (alive.expired()) return;
              --inflight_;
              busy_trays_.erase(tray_index);
              if (ec && batch_ && batch_->state != PackmlState::kAborting)
                suspend_for(PromptKind::kFault,
                            "tilt table: homing failed (" + ec.message() + "); unhold to retry");
              schedule_pump();
            });
          });
}

void Controller::on_rock_done(int tray_index, std::error_code ec) {
  if (!batch_) return;
  Batch& b = *batch_;
  Tray& tray = b.trays.at(tray_index);
  if (ec) {
    if (b.state != PackmlState::kAborting && b.state != PackmlState::kAborted)
      suspend_for(PromptKind::kFault, "tilt table: the rock of tray " +
                                          std::to_string(tray_index + 1) + " stopped (" +
                                          ec.message() + "); unhold to rock again");
    schedule_pump();
    return;
  }
  complete_rock(tray);
}

void Controller::complete_rock(Tray& tray) {
  tray.rock_started = false;
  tray.phase = TrayPhase::kCure;
  if (table_owner_ == tray.index) table_owner_ = -1;
  persist(all_of({save_tray(batch_->id, tray),
                  log_step(batch_->id, "rock", "tray " + std::to_string(tray.index + 1) + " rocked",
                           clock_.now_s())}));
  schedule_pump();
}

void Controller::cure_step(Tray& tray) {
  Batch& b = *batch_;
  const double poured = tray.last_pour_s > 0 ? tray.last_pour_s : tray.first_pour_s;
  const double due = poured + b.job.recipe.demold_s;
  if (clock_.now_s() < due) {
    wake_tray_at(tray.index, due);
    return;
  }
  tray.phase = TrayPhase::kDemold;
  persist(save_tray(b.id, tray));
  open_demold_prompts(tray);
  schedule_pump();
}

void Controller::wake_tray_at(int tray_index, double cell_s) {
  auto it = wakes_.find(tray_index);
  if (it != wakes_.end() && it->second <= cell_s + 1e-9) return;
  wakes_[tray_index] = cell_s;
  at(cell_s, [this, tray_index, cell_s] {
    auto armed = wakes_.find(tray_index);
    if (armed != wakes_.end() && armed->second == cell_s) wakes_.erase(armed);
    schedule_pump();
  });
}

void Controller::check_complete() {
  Batch& b = *batch_;
  if (b.count(ReplicaState::kGood) < b.target || b.in_progress() > 0 || busy()) return;
  b.finished_s = clock_.now_s();
  set_state(PackmlState::kComplete, "");
}

}  // namespace flexcast::cell
