#include "cell/api/http_session.h"

#include <boost/beast/websocket/rfc6455.hpp>

#include "cell/api/api_token.h"
#include "cell/api/event_auth.h"
#include "cell/api/event_session.h"

namespace flexcast::cell::detail {

namespace beast = boost::beast;
namespace http = beast::http;

namespace {

constexpr std::size_t kMaxDrainBytes = 64u << 20;  ///< what a lingering close reads at most

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  return true;
}

}  // namespace

bool authorised(std::string_view authorization, std::string_view token) {
  constexpr std::string_view kScheme = "Bearer ";
  if (authorization.size() <= kScheme.size() ||
      !iequals(authorization.substr(0, kScheme.size()), kScheme))
    return false;
  std::string_view presented = authorization.substr(kScheme.size());
  while (!presented.empty() && presented.front() == ' ') presented.remove_prefix(1);
  while (!presented.empty() && presented.back() == ' ') presented.remove_suffix(1);
  return tokens_equal(presented, token);
}

HttpSession::HttpSession(boost::asio::ip::tcp::socket socket, std::shared_ptr<ServerState> state)
    : stream_(std::move(socket)), state_(std::move(state)) {}

HttpSession::~HttpSession() {
  if (id_ != 0) state_->sessions.erase(id_);
}

void HttpSession::run() {
  id_ = state_->next_session_id++;
  state_->sessions[id_] = weak_from_this();
  read_request();
}

void HttpSession::close() {
  beast::error_code ignored;
  stream_.socket().shutdown(boost::asio::ip::tcp::socket::shutdown_both, ignored);
  stream_.close();
}

void HttpSession::read_request() {
  parser_.emplace();
  parser_->body_limit(state_->options.max_body_bytes);
  stream_.expires_after(state_->options.request_timeout);
  http::async_read(
      stream_, buffer_, *parser_,
      [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
}

void HttpSession::on_read(beast::error_code ec) {
  if (ec == http::error::body_limit) {
    state_->count_reply(413);
    reply(api_error_reply(413, "the request body is over " +
                                   std::to_string(state_->options.max_body_bytes) + " bytes"),
          false);
    return;
  }
  if (ec == http::error::header_limit) {
    state_->count_reply(431);
    reply(api_error_reply(431, "the request's header fields are too large"), false);
    return;
  }
  if (ec == beast::error::timeout) ++state_->counters.timeouts;
  if (ec) return close();  // EOF, timeout, reset, or a request that is not HTTP
  Request request = parser_->release();
  if (!state_->running) return close();
  serve(request);
}

void HttpSession::serve(Request& request) {
  const bool keep_alive = request.keep_alive();
  const std::string_view target(request.target().data(), request.target().size());
  const auto header = [&](http::field field) {
    const auto value = request[field];
    return std::string_view(value.data(), value.size());
  };
  const bool event_stream = target.substr(0, target.find('?')) == "/api/events";
  // Only the event stream takes the token elsewhere than the header (a browser's WebSocket).
  const TokenCarrier carrier =
      event_stream ? event_stream_token(header(http::field::authorization),
                                        header(http::field::sec_websocket_protocol), target,
                                        state_->options.token)
      : authorised(header(http::field::authorization), state_->options.token)
          ? TokenCarrier::kHeader
          : TokenCarrier::kNone;
  if (carrier == TokenCarrier::kNone) {
    state_->count_reply(401);
    return reply(api_error_reply(401,
                                 "missing or wrong bearer token (Authorization: Bearer "
                                 "TOKEN; the token is in the state directory's token file)"),
                 keep_alive);
  }
  if (event_stream) {
    if (beast::websocket::is_upgrade(request))
      return upgrade_to_event_stream(std::move(request), carrier);
    state_->count_reply(426);
    return reply(api_error_reply(426, "/api/events is a WebSocket: send an Upgrade request"),
                 keep_alive);
  }
  const std::string_view method(request.method_string().data(), request.method_string().size());
  const ApiReply api_reply =
      route_api_request(state_->api, method, target, request.body(), state_->metrics_text());
  state_->count_reply(api_reply.http_status);
  reply(api_reply, keep_alive);
}

void HttpSession::reply(const ApiReply& api_reply, bool keep_alive) {
  response_ = Response(static_cast<http::status>(api_reply.http_status), 11);
  response_.set(http::field::server, "flexcast-celld");
  response_.set(http::field::content_type, api_reply.content_type);
  response_.set(http::field::cache_control, "no-store");
  if (api_reply.http_status == 401) response_.set(http::field::www_authenticate, "Bearer");
  if (!api_reply.allow.empty()) response_.set(http::field::allow, api_reply.allow);
  response_.keep_alive(keep_alive);
  response_.body() = api_reply.body;
  response_.prepare_payload();
  stream_.expires_after(state_->options.write_timeout);
  http::async_write(stream_, response_,
                    [self = shared_from_this(), close_after = !keep_alive](
                        beast::error_code ec, std::size_t) { self->on_write(ec, close_after); });
}

void HttpSession::on_write(beast::error_code ec, bool close_after) {
  if (ec == beast::error::timeout) ++state_->counters.timeouts;
  if (ec) return close();
  if (close_after) return drain_then_close();
  read_request();
}

// A lingering close: after the reply, stop sending and read what the client still sends (the
// rest of a refused body) until it closes, so the kernel does not reset the connection before
// the client has read the reply.
void HttpSession::drain_then_close() {
  beast::error_code ignored;
  stream_.socket().shutdown(boost::asio::ip::tcp::socket::shutdown_send, ignored);
  stream_.expires_after(state_->options.write_timeout);
  drain_some(0);
}

void HttpSession::drain_some(std::size_t drained_bytes) {
  if (drained_bytes > kMaxDrainBytes) return close();
  stream_.async_read_some(
      boost::asio::buffer(drain_buffer_),
      [self = shared_from_this(), drained_bytes](beast::error_code ec, std::size_t n) {
        if (ec) return self->close();
        self->drain_some(drained_bytes + n);
      });
}

void HttpSession::upgrade_to_event_stream(Request request, TokenCarrier carrier) {
  auto events = std::make_shared<EventSession>(stream_.release_socket(), state_);
  events->run(std::move(request), carrier == TokenCarrier::kSubprotocol);
}

}  // namespace flexcast::cell::detail
