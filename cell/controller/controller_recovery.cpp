// Device activation, events, and the sequences that are not the batch's flow: Starting, unhold
// (with reconciliation), abort / e-stop, reset, and the recovery after a restart.
//
//   restart ─► journal: batch Held ─► activate devices ─► reconcile:
//     dispenser: wait until it is not dosing ─► each journalled shot: last_shot_id ≥ id ?
//                 (dispensed volume within 0.5 % ? done : cut short → replica scrapped)
//                 : never started (re-issued with the same id on unhold) ─► clear a latched
//                 watchdog alarm ─► next shot id = max(journal, device) + 1
//     tilt:      wait until it stands still ─► a journalled rock: move counter advanced ? done
//                 : rock again
//     printer:   a support journalled "printing" ─► interrupted (printed again)
//   ─► ready (Held; the operator unholds)
#include <boost/asio/post.hpp>
#include <cmath>

#include "cell/batch/schedule.h"
#include "cell/controller/async_chain.h"
#include "cell/controller/controller.h"
#include "drivers/dispenser/volume_text.h"
#include "drivers/emergency_stop.h"

namespace flexcast::cell {

using drivers::DispenserState;
using drivers::DriverError;
using drivers::TiltState;

void Controller::activate_devices() {
  auto handler = [this, alive = std::weak_ptr<bool>(alive_)](const drivers::DeviceEvent& e) {
    if (!alive.expired()) on_device_event(e);
  };
  devices_.printer().set_event_handler(handler);
  devices_.dispenser().set_event_handler(handler);
  devices_.tilt().set_event_handler(handler);
  const std::string error = devices_.configure();
  if (!error.empty()) emit({{"type", "device_error"}, {"error", error}});
  auto pending = std::make_shared<int>(3);
  auto one_done = [this, pending, alive = std::weak_ptr<bool>(alive_)](const char* device,
                                                                       std::error_code ec) {
    if (alive.expired()) return;
    if (ec) emit({{"type", "device_error"}, {"device", device}, {"error", ec.message()}});
    if (--*pending == 0) after_activation();
  };
  devices_.printer().activate([one_done](std::error_code ec) { one_done("printer", ec); });
  devices_.dispenser().activate([one_done](std::error_code ec) { one_done("dispenser", ec); });
  devices_.tilt().activate([one_done](std::error_code ec) { one_done("tilt", ec); });
}

void Controller::after_activation() {
  if (!batch_ || !recovering_) {
    ready_ = true;
    schedule_pump();
    return;
  }
  acting_ = true;
  acting_what_ = "recovery";
  reconcile([this](const std::string& error) {
    acting_ = false;
    recovering_ = false;
    ready_ = true;
    if (!error.empty()) {
      batch_->hold_reason += "; reconcile: " + error;
      persist(save_batch(*batch_));
    }
    for (const auto& [id, prompt] : batch_->prompts)
      if (prompt.open) schedule_auto_answer(prompt);
    emit({{"type", "recovered"}, {"reason", batch_->hold_reason}});
    schedule_pump();
  });
}

void Controller::on_device_event(const drivers::DeviceEvent& e) {
  emit({{"type", "device"},
        {"device", e.device},
        {"event", to_string(e.kind)},
        {"message", e.message}});
  if (e.kind == drivers::EventKind::kLinkLost) ++link_errors_[e.device];
  if (!batch_ || !ready_) return;
  switch (e.kind) {
    case drivers::EventKind::kThermalRunaway:
    case drivers::EventKind::kHalted:
      suspend_for(PromptKind::kFault,
                  "printer halted (" + e.message + "): reset or power-cycle it, then unhold");
      break;
    case drivers::EventKind::kLinkLost:
      suspend_for(PromptKind::kFault,
                  e.device + ": link lost (" + e.message + "); reconnect it, then unhold");
      break;
    case drivers::EventKind::kAlarm:
      suspend_for(PromptKind::kFault,
                  "dispenser alarm: " + e.message + "; fix the cause, then unhold");
      break;
    case drivers::EventKind::kFault:
      suspend_for(PromptKind::kFault, "tilt table fault: " + e.message + "; fix it, then unhold");
      break;
    default:
      break;
  }
}

// ---------------------------------------------------------------- reconciliation

void Controller::poll_until(Probe probe, int attempts_left, ChainNext next) {
  probe([this, probe, attempts_left, next, alive = std::weak_ptr<bool>(alive_)](
            bool finished, const std::string& error) {
    if (alive.expired()) return;
    if (finished) return next(error);
    if (attempts_left <= 0) return next(error);
    at(clock_.now_s() + kPollWallS * clock_.time_scale(),
       [this, probe, attempts_left, next] { poll_until(probe, attempts_left - 1, next); });
  });
}

ChainStep Controller::wait_dispenser_quiet() {
  return [this](ChainNext next) {
    Probe probe = [this](std::function<void(bool, const std::string&)> report) {
      devices_.dispenser().refresh([report](std::error_code ec, const drivers::DispenserStatus& s) {
        const bool moving = s.state == DispenserState::kPriming ||
                            s.state == DispenserState::kDosing ||
                            s.state == DispenserState::kPurging;
        if (ec) return report(false, "dispenser: " + ec.message());
        report(!moving, moving ? "dispenser: still busy after 30 s" : "");
      });
    };
    poll_until(probe, static_cast<int>(30 / kPollWallS), next);
  };
}

ChainStep Controller::settle_journalled_shots() {
  return [this](ChainNext next) {
    const drivers::DispenserStatus s = devices_.dispenser().read();
    Batch& b = *batch_;
    std::vector<Journal::Work> works;
    for (auto& [id, shot] : b.shots) {
      if (shot.state != ShotState::kJournalled || shots_in_flight_.count(id)) continue;
      if (s.last_shot_id < id) continue;  // never started: poured later with the same id
      const double dispensed = s.last_shot_id == id ? s.shot_dispensed_ml : shot.volume_ml;
      settle_shot(shot, dispensed, clock_.now_s(), "reconciled after a restart");
      Replica& r = b.replicas.at(shot.replica_id);
      b.molds[r.slot].casts += 1;
      works.push_back(save_shot(b.id, shot));
      works.push_back(save_replica(b.id, r));
      works.push_back(save_mold(b.id, b.molds[r.slot]));
      works.push_back(save_tray(b.id, b.trays.at(r.tray)));
      works.push_back(log_step(b.id, "reconcile",
                               "shot " + std::to_string(id) + ": device last_shot_id " +
                                   std::to_string(s.last_shot_id) + ", dispensed " +
                                   drivers::ml_text(dispensed) + " -> " + to_string(shot.state),
                               clock_.now_s()));
    }
    next_shot_id_ = std::max(next_shot_id_, s.last_shot_id + 1);
    if (works.empty()) return next("");
    persist(all_of(std::move(works)), [next] { next(""); });
  };
}

ChainStep Controller::clear_dispenser_alarms(bool watchdog_only) {
  return [this, watchdog_only](ChainNext next) {
    const drivers::DispenserStatus s = devices_.dispenser().read();
    if (s.state != DispenserState::kAlarm) return next("");
    const bool only_watchdog =
        s.alarms.size() == 1 && s.alarms[0].find("watchdog") != std::string::npos;
    if (watchdog_only && !only_watchdog) return next("");
    std::string names;
    for (const std::string& a : s.alarms) names += (names.empty() ? "" : ", ") + a;
    persist(
        log_step(batch_ ? batch_->id : 0, "clear_alarms", "dispenser: " + names, clock_.now_s()),
        [this, next, names] {
          devices_.dispenser().clear_alarms(
              [this, next, names, alive = std::weak_ptr<bool>(alive_)](std::error_code ec) {
                if (alive.expired()) return;
                if (ec)
                  return next("dispenser alarm still latched (" + names + "): " + ec.message());
                devices_.dispenser().refresh(
                    [next](std::error_code, const drivers::DispenserStatus&) { next(""); });
              });
        });
  };
}

ChainStep Controller::wait_table_still() {
  return [this](ChainNext next) {
    Probe probe = [this](std::function<void(bool, const std::string&)> report) {
      devices_.tilt().refresh([report](std::error_code ec, const drivers::TiltStatus& t) {
        const bool moving = t.state == TiltState::kHoming || t.state == TiltState::kMoving ||
                            t.state == TiltState::kRocking;
        if (ec) return report(false, "tilt table: " + ec.message());
        report(!moving, moving ? "tilt table: still moving after 120 s" : "");
      });
    };
    poll_until(probe, static_cast<int>(120 / kPollWallS), next);
  };
}

ChainStep Controller::settle_journalled_rocks() {
  return [this](ChainNext next) {
    const drivers::TiltStatus t = devices_.tilt().read();
    Batch& b = *batch_;
    for (Tray& tray : b.trays) {
      if (tray.phase != TrayPhase::kRock || !tray.rock_started || busy_trays_.count(tray.index))
        continue;
      const bool done = t.move_counter > tray.rock_counter_before && t.state == TiltState::kIdle;
      persist(log_step(b.id, "reconcile",
                       "tray " + std::to_string(tray.index + 1) + " rock: move counter " +
                           std::to_string(tray.rock_counter_before) + " -> " +
                           std::to_string(t.move_counter) + (done ? ": done" : ": rocked again"),
                       clock_.now_s()));
      if (done) {
        complete_rock(tray);
      } else {
        tray.rock_started = false;
        persist(save_tray(b.id, tray));
      }
    }
    next("");
  };
}

void Controller::mark_prints_interrupted() {
  if (!batch_) return;
  for (std::size_t i = 0; i < inventory_.size(); ++i) {
    Support& s = inventory_[i];
    if (inventory_batch_[i] != batch_->id || s.state != SupportState::kPrinting) continue;
    if (print_running_) continue;
    s.state = SupportState::kInterrupted;
    persist(all_of(
        {save_support(batch_->id, s),
         log_step(batch_->id, "reconcile",
                  "support " + std::to_string(s.id) + " was printing: interrupted, printed again",
                  clock_.now_s())}));
  }
}

void Controller::reconcile(std::function<void(const std::string&)> done) {
  mark_prints_interrupted();
  run_chain({wait_dispenser_quiet(), settle_journalled_shots(), clear_dispenser_alarms(true),
             wait_table_still(), settle_journalled_rocks()},
            std::move(done));
}

// ---------------------------------------------------------------- sequences

ChainStep Controller::ready_table() {
  return [this](ChainNext next) {
    devices_.tilt().refresh([this, next, alive = std::weak_ptr<bool>(alive_)](
                                std::error_code ec, const drivers::TiltStatus& t) {
      if (alive.expired()) return;
      if (ec) return next("tilt table: " + ec.message());
      ready_table_from(t, next);
    });
  };
}

void Controller::ready_table_from(const drivers::TiltStatus& t, ChainNext next) {
  if (t.state == TiltState::kOffline) return next("tilt table: offline");
  auto home = [this, next] {
    persist(log_step(batch_->id, "home", "tilt table", clock_.now_s()), [this, next] {
      devices_.tilt().home([next, alive = std::weak_ptr<bool>(alive_)](std::error_code ec) {
        if (alive.expired()) return;
        next(ec ? "tilt table: homing failed: " + ec.message() : "");
      });
    });
  };
  if (t.state == TiltState::kFault || t.state == TiltState::kEstopped) {
    persist(log_step(batch_->id, "clear", std::string("tilt table ") + to_string(t.state),
                     clock_.now_s()),
            [this, next, home] {
              devices_.tilt().clear(
                  [next, home, alive = std::weak_ptr<bool>(alive_)](std::error_code ec) {
                    if (alive.expired()) return;
                    if (ec) return next("tilt table: clear failed: " + ec.message());
                    home();
                  });
            });
    return;
  }
  if (!t.homed) return home();
  next("");
}

ChainStep Controller::ready_printer() {
  return [this](ChainNext next) {
    const drivers::PrinterState s = devices_.printer().read().state;
    if (s != drivers::PrinterState::kHalted && s != drivers::PrinterState::kLinkLost &&
        s != drivers::PrinterState::kInactive) {
      return next("");
    }
    bool needed = false;
    for (const Mold& m : batch_->molds) needed = needed || m.support_id == 0;
    devices_.printer().deactivate();
    devices_.printer().activate(
        [next, needed, this, alive = std::weak_ptr<bool>(alive_)](std::error_code ec) {
          if (alive.expired()) return;
          if (ec && needed)
            return next("printer: cannot reconnect (" + ec.message() + ": " +
                        devices_.printer().read().last_error + ")");
          next("");
        });
  };
}

ChainStep Controller::check_resin() {
  return [this](ChainNext next) {
    devices_.dispenser().refresh([this, next, alive = std::weak_ptr<bool>(alive_)](
                                     std::error_code ec, const drivers::DispenserStatus& s) {
      if (alive.expired()) return;
      if (ec) return next("dispenser: " + ec.message());
      const CastingRecipe& r = batch_->job.recipe;
      const double reserve = options_.config.dispenser.reserve_ml;
      if (s.reservoir_a_ml < r.shot_a_ml() + reserve || s.reservoir_b_ml < r.shot_b_ml() + reserve)
        return next("resin still low: A " + drivers::ml_text(s.reservoir_a_ml) + ", B " +
                    drivers::ml_text(s.reservoir_b_ml));
      next("");
    });
  };
}

void Controller::begin_starting() {
  acting_ = true;
  acting_what_ = "starting";
  run_chain({wait_dispenser_quiet(), clear_dispenser_alarms(false), ready_table()},
            [this](const std::string& error) {
              acting_ = false;
              if (batch_->state != PackmlState::kStarting) return;
              if (!error.empty()) {
                suspend_for(PromptKind::kFault, "starting: " + error + "; fix it, then unhold");
                return;
              }
              set_state(PackmlState::kExecute);
            });
}

void Controller::begin_unhold() {
  acting_ = true;
  acting_what_ = "unhold";
  run_chain({wait_dispenser_quiet(), settle_journalled_shots(), clear_dispenser_alarms(false),
             check_resin(), wait_table_still(), settle_journalled_rocks(), ready_table(),
             ready_printer()},
            [this](const std::string& error) {
              acting_ = false;
              Batch& b = *batch_;
              if (b.state != PackmlState::kHeld && b.state != PackmlState::kSuspended) return;
              if (!error.empty()) {
                b.hold_reason = "unhold failed: " + error;
                persist(save_batch(b));
                emit({{"type", "unhold_failed"}, {"error", error}});
                return;
              }
              std::vector<Journal::Work> works;
              for (auto& [id, p] : b.prompts) {
                if (!p.open || (p.kind != PromptKind::kFault && p.kind != PromptKind::kRefill))
                  continue;
                p.open = false;
                p.answer = "resolved";
                p.answered_s = clock_.now_s();
                works.push_back(save_prompt(b.id, p));
              }
              if (!works.empty()) persist(all_of(std::move(works)));
              if (print_running_ && print_paused_ &&
                  devices_.printer().resume() == drivers::ReturnType::kOk) {
                print_paused_ = false;
              }
              set_state(PackmlState::kExecute);
            });
}

void Controller::begin_abort(bool estop) {
  if (estop) {
    drivers::EmergencyStopTargets targets{&devices_.printer(), &devices_.dispenser(),
                                          &devices_.tilt()};
    ++inflight_;
    drivers::emergency_stop_all(targets, [this, alive = std::weak_ptr<bool>(alive_)](
                                             const drivers::EmergencyStopReport& report) {
      if (alive.expired()) return;
      --inflight_;
      emit({{"type", "estop"},
            {"delivered", report.all_delivered()},
            {"total_ms", report.total_ms}});
      schedule_pump();
    });
  } else {
    if (print_running_) devices_.printer().abort();
    ++inflight_;
    devices_.dispenser().stop([this, alive = std::weak_ptr<bool>(alive_)](std::error_code) {
      if (alive.expired()) return;
      --inflight_;
      schedule_pump();
    });
    ++inflight_;
    devices_.tilt().stop([this, alive = std::weak_ptr<bool>(alive_)](std::error_code) {
      if (alive.expired()) return;
      --inflight_;
      schedule_pump();
    });
  }
  if (!batch_ || batch_->state == PackmlState::kAborting || batch_->state == PackmlState::kAborted)
    return;
  acting_ = false;
  set_state(PackmlState::kAborting, estop ? "emergency stop: poured molds scrapped"
                                          : "aborted by the operator: poured molds scrapped");
  scrap_poured(estop ? "emergency stop" : "batch aborted");
}

void Controller::scrap_poured(const std::string& why) {
  Batch& b = *batch_;
  std::vector<Journal::Work> works;
  for (auto& [id, r] : b.replicas) {
    if (r.state != ReplicaState::kPouring && r.state != ReplicaState::kPoured) continue;
    r.state = ReplicaState::kScrapped;
    r.note = why + ": scrapped";
    works.push_back(save_replica(b.id, r));
    Shot& s = b.shots.at(r.shot_id);
    if (s.state == ShotState::kJournalled && !shots_in_flight_.count(s.id)) {
      s.state = ShotState::kNotStarted;
      works.push_back(save_shot(b.id, s));
    }
  }
  for (auto& [id, p] : b.prompts) {
    if (!p.open) continue;
    p.open = false;
    p.answer = "cancelled";
    works.push_back(save_prompt(b.id, p));
  }
  works.push_back(log_step(b.id, "abort", why, clock_.now_s()));
  persist(all_of(std::move(works)));
}

void Controller::begin_reset() {
  acting_ = true;
  acting_what_ = "reset";
  set_state(PackmlState::kResetting);
  run_chain({wait_dispenser_quiet(), clear_dispenser_alarms(false),
             [this](ChainNext next) {
               devices_.tilt().refresh([this, next, alive = std::weak_ptr<bool>(alive_)](
                                           std::error_code, const drivers::TiltStatus& t) {
                 if (alive.expired()) return;
                 if (t.state != TiltState::kFault && t.state != TiltState::kEstopped)
                   return next("");
                 devices_.tilt().clear([next](std::error_code) { next(""); });
               });
             }},
            [this](const std::string& error) {
              Batch& b = *batch_;
              // A shot the device never confirmed stays in the journal as not started.
              std::vector<Journal::Work> works;
              for (auto& [id, s] : b.shots) {
                if (s.state != ShotState::kJournalled) continue;
                s.state = ShotState::kNotStarted;
                works.push_back(save_shot(b.id, s));
              }
              works.push_back(log_step(b.id, "reset", error.empty() ? "devices cleared" : error,
                                       clock_.now_s()));
              b.state = PackmlState::kIdle;
              works.push_back(save_batch(b));
              works.push_back(close_batch(b.id));
              release_supports(b.id);
              persist(all_of(std::move(works)));
              const std::int64_t id = b.id;
              batch_.reset();
              table_owner_ = -1;
              acting_ = false;
              emit({{"type", "state"}, {"state", "Idle"}, {"closed_batch", id}});
            });
}

}  // namespace flexcast::cell
