#pragma once
// The cell's operator API: HTTP/1.1 JSON routes (api_routes.h) and a WebSocket event stream
// (/api/events) over Boost.Beast, on the cell's io_context. Every request, the WebSocket upgrade
// included, must carry `Authorization: Bearer TOKEN`. Nothing here blocks: each read and write
// has a deadline, and a WebSocket client that falls behind is closed rather than waited for.
//
//   start(): bind ─► listen ─► subscribe to CellApi events ─► accept loop
//   accept ─► HttpSession (http_session.h) ─► keep-alive requests ─► close
//                      └─ GET /api/events + Upgrade ─► EventSession (event_session.h)
//   CellApi event ─► JSON text ─► queued on every EventSession
//   stop(): close the acceptor and every session, unsubscribe

#include <boost/asio/io_context.hpp>
#include <boost/system/error_code.hpp>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "cell/api/cell_api.h"

namespace flexcast::cell {

namespace detail {
struct ServerState;
}

/// Options of ApiServer.
struct ApiServerOptions {
  std::string listen_address = "127.0.0.1";          ///< IP address to bind (loopback by default)
  std::uint16_t port = 8480;                         ///< TCP port; 0 picks a free one (see port())
  std::string token;                                 ///< bearer token every request must carry
  std::size_t max_body_bytes = 1 << 20;              ///< larger request bodies get 413
  std::chrono::milliseconds request_timeout{30000};  ///< a whole request (or keep-alive idle)
  std::chrono::milliseconds write_timeout{10000};    ///< writing one reply or event
  std::size_t max_connections = 256;                 ///< more are answered 503 and closed
  std::size_t max_queued_events = 1024;  ///< a WebSocket this many events behind is closed
};

/// Splits "HOST:PORT" (or "[V6]:PORT") into `options`; false when malformed.
bool parse_listen_address(const std::string& host_port, ApiServerOptions& options);

/// The HTTP/WebSocket API server of the cell.
class ApiServer {
 public:
  /// A server for `api` on `io` (which must outlive it); nothing is bound until start().
  ApiServer(boost::asio::io_context& io, CellApi& api, ApiServerOptions options);
  /// Stops the server (see stop()).
  ~ApiServer();
  ApiServer(const ApiServer&) = delete;
  ApiServer& operator=(const ApiServer&) = delete;

  /// Binds, listens and starts accepting; `ec` set if the address cannot be bound or no token
  /// is given. Call on the io_context's thread (or before it runs).
  void start(boost::system::error_code& ec);
  /// Closes the listener and every connection, and stops the event subscription.
  void stop();
  /// The bound TCP port (useful with port 0); 0 before start().
  std::uint16_t port() const;
  /// Connections open now (HTTP and WebSocket).
  std::size_t open_connections() const;
  /// WebSocket event streams open now.
  std::size_t open_event_streams() const;

 private:
  std::shared_ptr<detail::ServerState> state_;
};

}  // namespace flexcast::cell
