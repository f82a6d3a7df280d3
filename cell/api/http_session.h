#pragma once
// Internal to the API server: one HTTP/1.1 connection.
//
//   read request (deadline: request_timeout) ──► token? ── no ──► 401
//        (the header; for /api/events also the "bearer" subprotocol or ?token=, event_auth.h)
//        │ body over the limit ─► 413, drain, close        └ yes ─► /api/events upgrade? ─►
//        EventSession │ timeout / EOF / error ─► close                            └
//        route_api_request ─► reply
//   write reply (deadline: write_timeout) ──► keep-alive ? read the next request : close

#include <array>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/http.hpp>
#include <memory>
#include <optional>

#include "cell/api/event_auth.h"
#include "cell/api/server_state.h"

namespace flexcast::cell::detail {

/// One HTTP connection of the API server.
class HttpSession : public Session, public std::enable_shared_from_this<HttpSession> {
 public:
  /// Takes an accepted socket; run() starts reading.
  HttpSession(boost::asio::ip::tcp::socket socket, std::shared_ptr<ServerState> state);
  ~HttpSession() override;
  /// Registers the session with the server and reads the first request.
  void run();
  void close() override;

 private:
  using Request = boost::beast::http::request<boost::beast::http::string_body>;
  using Response = boost::beast::http::response<boost::beast::http::string_body>;

  void read_request();
  void on_read(boost::system::error_code ec);
  void serve(Request& request);
  void reply(const ApiReply& api_reply, bool keep_alive);
  void on_write(boost::system::error_code ec, bool close_after);
  void drain_then_close();
  void drain_some(std::size_t drained_bytes);
  void upgrade_to_event_stream(Request request, TokenCarrier carrier);

  boost::beast::tcp_stream stream_;
  boost::beast::flat_buffer buffer_;
  std::optional<boost::beast::http::request_parser<boost::beast::http::string_body>> parser_;
  Response response_;
  std::array<char, 16384> drain_buffer_{};  ///< what a lingering close reads into
  std::shared_ptr<ServerState> state_;
  std::uint64_t id_ = 0;
};

/// Whether `authorization` (the header's value) is "Bearer TOKEN" with the server's token.
bool authorised(std::string_view authorization, std::string_view token);

}  // namespace flexcast::cell::detail
