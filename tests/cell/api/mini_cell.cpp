#include "tests/cell/api/mini_cell.h"

#include <algorithm>
#include <filesystem>

namespace flexcast::cell::testing {

using nlohmann::json;

namespace {

/// Commands allowed in each state, and where they lead (PackML, acting states collapsed).
std::string command_target(const std::string& state, const std::string& command, bool has_batch) {
  if (command == "abort" || command == "estop")
    return has_batch && state != "Aborted" ? "Aborted" : "";
  if (command == "start") return has_batch && state == "Idle" ? "Execute" : "";
  if (command == "hold") return state == "Execute" ? "Held" : "";
  if (command == "suspend") return state == "Execute" ? "Suspended" : "";
  if (command == "unhold") return state == "Held" || state == "Suspended" ? "Execute" : "";
  if (command == "stop")
    return state == "Execute" || state == "Held" || state == "Suspended" ? "Stopped" : "";
  if (command == "reset")
    return state == "Complete" || state == "Stopped" || state == "Aborted" ? "Idle" : "";
  return "";
}

}  // namespace

json MiniCell::status() const {
  json doc = {{"state", state_}, {"time_s", time_s_}};
  if (!has_batch_) {
    doc["batch"] = nullptr;
    return doc;
  }
  const int remaining = std::max(0, target_ - good_);
  doc["batch"] = {{"id", batch_id_},   {"job_dir", job_dir_},
                  {"target", target_}, {"good", good_},
                  {"faulty", faulty_}, {"shots", shots_},
                  {"molds", molds_},   {"planned_finish_s", time_s_ + 60.0 * remaining}};
  return doc;
}

json MiniCell::devices() const {
  return {{"printer",
           {{"link", "up"}, {"state", "idle"}, {"supports_printed", has_batch_ ? molds_ : 0}}},
          {"dispenser", {{"link", "up"}, {"state", "idle"}, {"shots", shots_}}},
          {"tilt", {{"link", "up"}, {"state", "homed"}}}};
}

json MiniCell::prompts() const {
  json list = json::array();
  for (const Prompt& p : prompts_) {
    const bool demold = p.kind == "demold";
    list.push_back(
        {{"id", p.id},
         {"kind", p.kind},
         {"text", demold ? "demold mold " + std::to_string(p.mold) + " and judge it"
                         : "prepare, seal and seat the molds"},
         {"molds", demold ? json::array({p.mold}) : json::array()},
         {"buttons", demold ? json::array({"good", "faulty"}) : json::array({"confirm"})}});
  }
  return list;
}

ApiOutcome MiniCell::submit(const json& request) {
  if (has_batch_ && state_ != "Idle")
    return refuse(409, "a batch is " + state_ + ": reset it before submitting another");
  const std::string dir = request.at("job_dir").get<std::string>();
  if (!std::filesystem::exists(std::filesystem::path(dir) / "recipe.json"))
    return refuse(400, dir + " has no recipe.json", "job_dir");
  has_batch_ = true;
  ++batch_id_;
  job_dir_ = dir;
  target_ = request.at("replicas").get<int>();
  molds_ = request.at("molds").get<int>();
  good_ = faulty_ = shots_ = 0;
  prompts_.clear();
  ++changes_;
  ++time_s_;
  emit({{"type", "batch"}, {"batch", status()["batch"]}});
  ApiOutcome outcome;
  outcome.http_status = 201;
  outcome.body = status();
  return outcome;
}

ApiOutcome MiniCell::command(const std::string& name) {
  const std::string target = command_target(state_, name, has_batch_);
  if (target.empty()) return refuse(409, "cannot " + name + " in state " + state_);
  ++changes_;
  ++time_s_;
  if (name == "reset") has_batch_ = false;
  if (target == "Aborted" || target == "Stopped" || name == "reset") prompts_.clear();
  set_state(target);
  if (name == "start") open_prompt("prepare", -1);
  ApiOutcome outcome;
  outcome.body = status();
  return outcome;
}

ApiOutcome MiniCell::confirm(const std::string& prompt_id, const std::string& answer) {
  const auto it = std::find_if(prompts_.begin(), prompts_.end(),
                               [&](const Prompt& p) { return p.id == prompt_id; });
  if (it == prompts_.end()) return refuse(404, "no open prompt " + prompt_id);
  if (state_ != "Execute") return refuse(409, "prompts are answered in Execute, not " + state_);
  const Prompt prompt = *it;
  const bool demold = prompt.kind == "demold";
  if (demold == (answer == "confirm"))
    return refuse(
        400,
        std::string("prompt ") + prompt_id + " takes " + (demold ? "good or faulty" : "confirm"),
        "answer");
  prompts_.erase(it);
  ++changes_;
  ++time_s_;
  emit({{"type", "prompt_closed"}, {"id", prompt_id}, {"answer", answer}, {"time_s", time_s_}});
  if (!demold) {
    for (int mold = 0; mold < molds_; ++mold) {
      ++shots_;
      open_prompt("demold", mold);
    }
  } else {
    answer_demold(answer);
  }
  ApiOutcome outcome;
  outcome.body = status();
  return outcome;
}

void MiniCell::answer_demold(const std::string& answer) {
  (answer == "good" ? good_ : faulty_) += 1;
  emit({{"type", "replica"}, {"result", answer}, {"good", good_}, {"time_s", time_s_}});
  const bool cycle_done = std::none_of(prompts_.begin(), prompts_.end(),
                                       [](const Prompt& p) { return p.kind == "demold"; });
  if (good_ >= target_) {
    prompts_.clear();
    set_state("Complete");
  } else if (cycle_done) {
    open_prompt("prepare", -1);
  }
}

std::string MiniCell::metrics() const {
  return "# TYPE flexcast_batch_good gauge\nflexcast_batch_good " + std::to_string(good_) +
         "\n# TYPE flexcast_batch_shots_total counter\nflexcast_batch_shots_total " +
         std::to_string(shots_) + "\n";
}

std::uint64_t MiniCell::subscribe(std::function<void(const json&)> on_event) {
  subscribers_[next_subscription_] = std::move(on_event);
  return next_subscription_++;
}

void MiniCell::unsubscribe(std::uint64_t subscription) {
  subscribers_.erase(subscription);
}

void MiniCell::emit(json event) {
  if (!event.contains("time_s")) event["time_s"] = time_s_;
  auto copy = subscribers_;  // a subscriber may unsubscribe while being called
  for (auto& [id, on_event] : copy) on_event(event);
}

void MiniCell::set_state(const std::string& state) {
  state_ = state;
  emit({{"type", "state"}, {"state", state}, {"time_s", time_s_}});
}

void MiniCell::open_prompt(const std::string& kind, int mold) {
  Prompt prompt{"p" + std::to_string(next_prompt_++), kind, mold};
  prompts_.push_back(prompt);
  emit({{"type", "prompt"}, {"id", prompt.id}, {"kind", kind}, {"time_s", time_s_}});
}

ApiOutcome MiniCell::refuse(int http_status, std::string error, std::string field) {
  ApiOutcome outcome;
  outcome.http_status = http_status;
  outcome.error = std::move(error);
  outcome.field = std::move(field);
  return outcome;
}

}  // namespace flexcast::cell::testing
