#pragma once
// A small, real CellApi for the API's tests and bench while the controller is elsewhere: a batch
// with PackML states, casting cycles whose prompts (prepare, then one demold per mold) drive the
// counts, refusals with the statuses the controller gives (400 naming the field, 404, 409), and
// events for every change. No devices: a confirmed prepare pours one shot per mold at once.
//
//   (no batch) ─submit─► Idle ─start─► Execute ─(prepare confirmed)─► demold prompts ─(good ≥
//   target)─► Complete
//                                      hold/suspend ─► Held/Suspended ─unhold─► Execute
//                  stop ─► Stopped   abort/estop ─► Aborted   reset (Complete/Stopped/Aborted) ─►
//                  no batch

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "cell/api/cell_api.h"

namespace flexcast::cell::testing {

/// An in-memory cell with a batch, prompts and events (use on one thread).
class MiniCell : public CellApi {
 public:
  nlohmann::json status() const override;
  nlohmann::json devices() const override;
  nlohmann::json prompts() const override;
  ApiOutcome submit(const nlohmann::json& request) override;
  ApiOutcome command(const std::string& name) override;
  ApiOutcome confirm(const std::string& prompt_id, const std::string& answer) override;
  std::string metrics() const override;
  std::uint64_t subscribe(std::function<void(const nlohmann::json&)> on_event) override;
  void unsubscribe(std::uint64_t subscription) override;

  /// Sends `event` to every subscriber (tests use it to flood a stream).
  void emit(nlohmann::json event);
  /// Subscriptions open now.
  std::size_t subscribers() const { return subscribers_.size(); }
  /// Requests that changed something (submit, command, confirm that succeeded).
  int changes() const { return changes_; }

 private:
  struct Prompt {
    std::string id;
    std::string kind;  ///< "prepare" or "demold"
    int mold = -1;     ///< demold: the mold slot
  };
  void set_state(const std::string& state);
  void open_prompt(const std::string& kind, int mold);
  void answer_demold(const std::string& answer);
  static ApiOutcome refuse(int http_status, std::string error, std::string field = {});

  std::string state_ = "Idle";
  bool has_batch_ = false;
  int batch_id_ = 0;
  std::string job_dir_;
  int target_ = 0, molds_ = 0, good_ = 0, faulty_ = 0, shots_ = 0;
  int next_prompt_ = 1;
  int changes_ = 0;
  double time_s_ = 0;  ///< cell time: one second per change, for the events
  std::vector<Prompt> prompts_;
  std::map<std::uint64_t, std::function<void(const nlohmann::json&)>> subscribers_;
  std::uint64_t next_subscription_ = 1;
};

}  // namespace flexcast::cell::testing
