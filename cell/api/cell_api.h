#pragma once
// What the HTTP/WebSocket API (cell/api/http_server.h) and cellctl need from the cell: the batch
// controller seen as a handful of JSON documents and commands. The controller (cell/controller/)
// implements it; the API server never touches devices or the journal itself.
//
// Threading: every member is called on the cell's one io_context thread, and event callbacks
// are invoked on it too, so implementations need no locks.
//
//   HTTP request ──► ApiServer ──► CellApi::status()/submit()/command()/confirm() ──► JSON reply
//   controller event ──► CellApi subscriber ──► ApiServer ──► every open WebSocket

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

namespace flexcast::cell {

/// The outcome of a request that may change the cell.
struct ApiOutcome {
  int http_status =
      200;            ///< 200/202 done or accepted, 400 bad value, 409 not allowed in this state
  std::string field;  ///< with 400: the request field that is wrong ("replicas")
  std::string error;  ///< with 4xx: one line for people
  nlohmann::json body = nlohmann::json::object();  ///< with 2xx: the reply document
};

/// The cell as the API sees it.
class CellApi {
 public:
  virtual ~CellApi() = default;
  /// GET /api/status: `state`, `batch.{id,target,good,faulty,shots,molds,planned_finish_s}`, ...
  virtual nlohmann::json status() const = 0;
  /// GET /api/devices: one object per device (`printer`, `dispenser`, `tilt`) with its snapshot.
  virtual nlohmann::json devices() const = 0;
  /// GET /api/prompts: open operator prompts (`id`, `text`, `molds`, `buttons`).
  virtual nlohmann::json prompts() const = 0;
  /// POST /api/batches {"job_dir", "replicas", "molds"}: a new batch (Idle until `start`).
  virtual ApiOutcome submit(const nlohmann::json& request) = 0;
  /// POST /api/commands/NAME: start, hold, unhold, suspend, stop, abort, reset, estop.
  virtual ApiOutcome command(const std::string& name) = 0;
  /// POST /api/prompts/ID {"answer": "confirm"|"good"|"faulty"}.
  virtual ApiOutcome confirm(const std::string& prompt_id, const std::string& answer) = 0;
  /// GET /metrics: Prometheus text exposition (states, counts, resin used, link errors, journal
  /// latency).
  virtual std::string metrics() const = 0;
  /// Calls `on_event` with every event (`{"type": ..., "time_s": ..., ...}`); returns its id.
  virtual std::uint64_t subscribe(std::function<void(const nlohmann::json&)> on_event) = 0;
  /// Stops the callbacks of a subscription.
  virtual void unsubscribe(std::uint64_t subscription) = 0;
};

}  // namespace flexcast::cell
