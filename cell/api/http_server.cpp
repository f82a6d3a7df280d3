#include "cell/api/http_server.h"

#include <boost/asio/ip/address.hpp>
#include <boost/asio/socket_base.hpp>
#include <charconv>
#include <vector>

#include "cell/api/http_session.h"
#include "cell/api/server_state.h"

namespace flexcast::cell {

namespace asio = boost::asio;
using asio::ip::tcp;

namespace detail {

std::string ServerState::metrics_text() const {
  std::string text =
      "# HELP flexcast_api_requests_total API requests answered, by HTTP status.\n"
      "# TYPE flexcast_api_requests_total counter\n";
  for (const auto& [status, count] : counters.by_status)
    text += "flexcast_api_requests_total{code=\"" + std::to_string(status) + "\"} " +
            std::to_string(count) + "\n";
  text +=
      "# HELP flexcast_api_connections Open API connections (HTTP and WebSocket).\n"
      "# TYPE flexcast_api_connections gauge\n"
      "flexcast_api_connections " +
      std::to_string(sessions.size()) + "\n" +
      "# HELP flexcast_api_event_streams Open WebSocket event streams.\n"
      "# TYPE flexcast_api_event_streams gauge\n"
      "flexcast_api_event_streams " +
      std::to_string(streams.size()) + "\n" +
      "# HELP flexcast_api_events_sent_total Events written to WebSocket clients.\n"
      "# TYPE flexcast_api_events_sent_total counter\n"
      "flexcast_api_events_sent_total " +
      std::to_string(counters.events_sent) + "\n" +
      "# HELP flexcast_api_slow_streams_closed_total WebSockets closed for falling behind.\n"
      "# TYPE flexcast_api_slow_streams_closed_total counter\n"
      "flexcast_api_slow_streams_closed_total " +
      std::to_string(counters.slow_streams_closed) + "\n" +
      "# HELP flexcast_api_timeouts_total Connections closed on a read or write deadline.\n"
      "# TYPE flexcast_api_timeouts_total counter\n"
      "flexcast_api_timeouts_total " +
      std::to_string(counters.timeouts) + "\n";
  return text;
}

namespace {

/// Sends one event to every open stream (a copy of the sinks: a sink may close its stream).
void broadcast(ServerState& state, const nlohmann::json& event) {
  if (state.streams.empty()) return;
  auto text = std::make_shared<const std::string>(event.dump());
  std::vector<std::function<void(const std::shared_ptr<const std::string>&)>> sinks;
  sinks.reserve(state.streams.size());
  for (const auto& [id, sink] : state.streams) sinks.push_back(sink);
  for (const auto& sink : sinks) sink(text);
}

void accept_next(const std::shared_ptr<ServerState>& state) {
  state->acceptor.async_accept([state](boost::system::error_code ec, tcp::socket socket) {
    if (!state->running) return;
    if (!ec) {
      if (state->sessions.size() >= state->options.max_connections) {
        state->count_reply(503);
        boost::system::error_code ignored;
        socket.close(ignored);  // over the limit: refuse rather than queue
      } else {
        boost::system::error_code ignored;
        socket.set_option(tcp::no_delay(true), ignored);  // replies are small: send them now
        std::make_shared<detail::HttpSession>(std::move(socket), state)->run();
      }
    }
    accept_next(state);  // an accept error (EMFILE, aborted handshake) must not stop the API
  });
}

}  // namespace
}  // namespace detail

bool parse_listen_address(const std::string& host_port, ApiServerOptions& options) {
  const auto colon = host_port.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == host_port.size()) return false;
  std::string host = host_port.substr(0, colon);
  if (host.size() > 2 && host.front() == '[' && host.back() == ']')
    host = host.substr(1, host.size() - 2);
  unsigned port = 0;
  const char* first = host_port.data() + colon + 1;
  const char* last = host_port.data() + host_port.size();
  const auto [end, ec] = std::from_chars(first, last, port);
  if (ec != std::errc() || end != last || port > 65535) return false;
  boost::system::error_code bad;
  asio::ip::make_address(host, bad);
  if (bad) return false;
  options.listen_address = host;
  options.port = static_cast<std::uint16_t>(port);
  return true;
}

ApiServer::ApiServer(asio::io_context& io, CellApi& api, ApiServerOptions options)
    : state_(std::make_shared<detail::ServerState>(io, api, std::move(options))) {}

ApiServer::~ApiServer() {
  stop();
}

void ApiServer::start(boost::system::error_code& ec) {
  ec.clear();
  if (state_->running) return;
  if (state_->options.token.empty()) {
    ec = make_error_code(boost::system::errc::invalid_argument);
    return;
  }
  const auto address = asio::ip::make_address(state_->options.listen_address, ec);
  if (ec) return;
  const tcp::endpoint endpoint(address, state_->options.port);
  auto& acceptor = state_->acceptor;
  acceptor.open(endpoint.protocol(), ec);
  if (!ec) acceptor.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) acceptor.bind(endpoint, ec);
  if (!ec) acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) {
    boost::system::error_code ignored;
    acceptor.close(ignored);
    return;
  }
  state_->running = true;
  std::weak_ptr<detail::ServerState> weak = state_;
  state_->subscription = state_->api.subscribe([weak](const nlohmann::json& event) {
    if (auto state = weak.lock(); state && state->running) detail::broadcast(*state, event);
  });
  state_->subscribed = true;
  detail::accept_next(state_);
}

void ApiServer::stop() {
  if (state_->subscribed) {
    state_->api.unsubscribe(state_->subscription);
    state_->subscribed = false;
  }
  state_->running = false;
  boost::system::error_code ignored;
  state_->acceptor.close(ignored);
  std::vector<std::shared_ptr<detail::Session>> open;
  for (const auto& [id, weak] : state_->sessions)
    if (auto session = weak.lock()) open.push_back(session);
  for (const auto& session : open) session->close();
}

std::uint16_t ApiServer::port() const {
  boost::system::error_code ec;
  const auto endpoint = state_->acceptor.local_endpoint(ec);
  return ec ? 0 : endpoint.port();
}

std::size_t ApiServer::open_connections() const {
  return state_->sessions.size();
}

std::size_t ApiServer::open_event_streams() const {
  return state_->streams.size();
}

}  // namespace flexcast::cell
