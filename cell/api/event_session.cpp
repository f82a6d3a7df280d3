#include "cell/api/event_session.h"

#include <boost/asio/buffer.hpp>

#include "cell/api/event_auth.h"

namespace flexcast::cell::detail {

namespace beast = boost::beast;
namespace websocket = beast::websocket;

EventSession::EventSession(boost::asio::ip::tcp::socket socket, std::shared_ptr<ServerState> state)
    : ws_(std::move(socket)), write_deadline_(ws_.get_executor()), state_(std::move(state)) {}

EventSession::~EventSession() {
  if (id_ == 0) return;
  state_->sessions.erase(id_);
  state_->streams.erase(id_);
}

void EventSession::run(beast::http::request<beast::http::string_body> upgrade,
                       bool select_bearer_subprotocol) {
  id_ = state_->next_session_id++;
  state_->sessions[id_] = weak_from_this();
  beast::get_lowest_layer(ws_).expires_never();  // the WebSocket's own timeouts take over
  ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
  ws_.set_option(websocket::stream_base::decorator(
      [select_bearer_subprotocol](websocket::response_type& response) {
        response.set(beast::http::field::server, "flexcast-celld");
        // A browser drops a connection whose reply selects none of the subprotocols it offered.
        if (select_bearer_subprotocol)
          response.set(beast::http::field::sec_websocket_protocol, std::string(kBearerSubprotocol));
      }));
  ws_.read_message_max(64 * 1024);
  ws_.text(true);
  ws_.async_accept(upgrade,
                   [self = shared_from_this()](beast::error_code ec) { self->on_accept(ec); });
}

void EventSession::close() {
  if (closed_) return;
  closed_ = true;
  write_deadline_.cancel();
  state_->streams.erase(id_);
  beast::get_lowest_layer(ws_).close();
}

void EventSession::on_accept(beast::error_code ec) {
  if (ec || !state_->running) return close();
  state_->count_reply(101);
  std::weak_ptr<EventSession> weak = shared_from_this();
  state_->streams[id_] = [weak](const std::shared_ptr<const std::string>& text) {
    if (auto self = weak.lock()) self->enqueue(text);
  };
  const nlohmann::json hello = {{"type", "hello"}, {"status", state_->api.status()}};
  enqueue(std::make_shared<const std::string>(hello.dump()));
  read_next();
}

void EventSession::enqueue(std::shared_ptr<const std::string> text) {
  if (closed_) return;
  if (queue_.size() >= state_->options.max_queued_events) {
    ++state_->counters.slow_streams_closed;
    return close();
  }
  queue_.push_back(std::move(text));
  if (!writing_) write_next();
}

void EventSession::write_next() {
  writing_ = true;
  write_deadline_.expires_after(state_->options.write_timeout);
  write_deadline_.async_wait([weak = weak_from_this()](beast::error_code ec) {
    if (ec) return;  // cancelled: the write finished
    if (auto self = weak.lock()) {
      ++self->state_->counters.timeouts;
      self->close();
    }
  });
  ws_.async_write(
      boost::asio::buffer(*queue_.front()),
      [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_write(ec); });
}

void EventSession::on_write(beast::error_code ec) {
  writing_ = false;
  write_deadline_.cancel();
  if (ec) return close();
  ++state_->counters.events_sent;
  queue_.pop_front();
  if (!queue_.empty() && !closed_) write_next();
}

void EventSession::read_next() {
  ws_.async_read(read_buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
    if (ec) return self->close();
    self->read_buffer_.consume(self->read_buffer_.size());
    self->read_next();
  });
}

}  // namespace flexcast::cell::detail
