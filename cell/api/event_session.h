#pragma once
// Internal to the API server: one WebSocket on /api/events. The first message is
// {"type":"hello","status":{...}}; then every CellApi event, as JSON text, in order.
//
//   accept upgrade (handshake deadline 30 s) ──► hello ──► [queue ─► write (deadline) ─► queue ...]
//        │ read loop: answers pings, ignores text, ends on close or idle timeout (pings kept alive)
//        └ queue longer than max_queued_events, or a write past its deadline ─► close (never wait)

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket/stream.hpp>
#include <deque>
#include <memory>
#include <string>

#include "cell/api/server_state.h"

namespace flexcast::cell::detail {

/// One WebSocket event stream of the API server.
class EventSession : public Session, public std::enable_shared_from_this<EventSession> {
 public:
  /// Takes the socket of an authorised upgrade request; run() accepts it.
  EventSession(boost::asio::ip::tcp::socket socket, std::shared_ptr<ServerState> state);
  ~EventSession() override;
  /// Completes the WebSocket handshake of `upgrade` (selecting the "bearer" subprotocol when the
  /// token came in Sec-WebSocket-Protocol), then streams events.
  void run(boost::beast::http::request<boost::beast::http::string_body> upgrade,
           bool select_bearer_subprotocol = false);
  void close() override;

 private:
  void on_accept(boost::system::error_code ec);
  void enqueue(std::shared_ptr<const std::string> text);
  void write_next();
  void on_write(boost::system::error_code ec);
  void read_next();

  boost::beast::websocket::stream<boost::beast::tcp_stream> ws_;
  boost::asio::steady_timer write_deadline_;
  boost::beast::flat_buffer read_buffer_;
  std::deque<std::shared_ptr<const std::string>> queue_;
  bool writing_ = false;
  bool closed_ = false;
  std::shared_ptr<ServerState> state_;
  std::uint64_t id_ = 0;
};

}  // namespace flexcast::cell::detail
