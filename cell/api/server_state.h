#pragma once
// Internal to the API server: what the listener and its sessions share. Sessions hold a
// shared_ptr to it, so a handler that completes after ApiServer is gone still finds it.

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>

#include "cell/api/api_routes.h"
#include "cell/api/cell_api.h"
#include "cell/api/http_server.h"

namespace flexcast::cell::detail {

/// Counters the server reports under /metrics.
struct ServerCounters {
  std::uint64_t requests_total = 0;        ///< requests answered
  std::map<int, std::uint64_t> by_status;  ///< requests answered, by HTTP status
  std::uint64_t events_sent = 0;           ///< events written to WebSockets
  std::uint64_t slow_streams_closed = 0;   ///< WebSockets closed for falling behind
  std::uint64_t timeouts = 0;              ///< connections closed on a deadline
};

/// One open connection, as the server sees it (to close it on stop()).
class Session {
 public:
  virtual ~Session() = default;
  /// Closes the socket; pending operations finish with operation_aborted.
  virtual void close() = 0;
};

/// State shared by the listener and the sessions; used only on the io_context's thread.
struct ServerState {
  boost::asio::io_context& io;
  CellApi& api;
  ApiServerOptions options;
  boost::asio::ip::tcp::acceptor acceptor;
  ServerCounters counters;
  bool running = false;
  std::uint64_t subscription = 0;
  bool subscribed = false;
  std::uint64_t next_session_id = 1;
  std::map<std::uint64_t, std::weak_ptr<Session>> sessions;  ///< every open connection
  /// Event sinks of the open WebSockets, by session id.
  std::map<std::uint64_t, std::function<void(const std::shared_ptr<const std::string>&)>> streams;

  ServerState(boost::asio::io_context& io_context, CellApi& cell, ApiServerOptions opts)
      : io(io_context), api(cell), options(std::move(opts)), acceptor(io_context) {}

  /// The server's own metrics in Prometheus text format.
  std::string metrics_text() const;
  /// Counts an answered request.
  void count_reply(int http_status) {
    ++counters.requests_total;
    ++counters.by_status[http_status];
  }
};

}  // namespace flexcast::cell::detail
