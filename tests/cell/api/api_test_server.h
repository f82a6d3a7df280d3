#pragma once
// Test helpers for the API: a MiniCell and an ApiServer on a free loopback port, served by an
// io_context on its own thread (as in celld), and a plain synchronous HTTP client.

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <future>
#include <map>
#include <memory>
#include <string>
#include <thread>

#include "cell/api/http_server.h"
#include "tests/cell/api/mini_cell.h"

namespace flexcast::cell::testing {

/// The token the test servers serve with.
inline const std::string kTestToken = "test-token-0123456789abcdef";

/// A running API server over a MiniCell.
class ApiTestServer {
 public:
  /// Starts the server with `options` (token and port 0 filled in when empty).
  explicit ApiTestServer(ApiServerOptions options = {}) {
    if (options.token.empty()) options.token = kTestToken;
    options.port = 0;
    server_ = std::make_unique<ApiServer>(io_, cell_, options);
    boost::system::error_code ec;
    server_->start(ec);
    if (ec) throw std::runtime_error("ApiServer::start: " + ec.message());
    port_ = server_->port();
    thread_ = std::thread([this] { io_.run(); });
  }
  /// The bound port.
  unsigned short port() const { return port_; }
  /// Runs `f` on the io_context's thread (where the cell lives) and returns its result.
  template <class F>
  auto on_cell(F f) {
    std::packaged_task<decltype(f())()> task(std::move(f));
    auto result = task.get_future();
    boost::asio::post(io_, [&task] { task(); });
    return result.get();
  }
  ~ApiTestServer() {
    on_cell([this] { server_->stop(); });
    work_.reset();
    thread_.join();
  }
  /// The cell (touch it through on_cell only).
  MiniCell& cell() { return cell_; }
  /// The server (touch it through on_cell only).
  ApiServer& server() { return *server_; }

 private:
  boost::asio::io_context io_;
  boost::asio::executor_work_guard<boost::asio::io_context::executor_type> work_ =
      boost::asio::make_work_guard(io_);
  MiniCell cell_;
  std::unique_ptr<ApiServer> server_;
  unsigned short port_ = 0;
  std::thread thread_;
};

/// One HTTP reply as a test sees it.
struct TestReply {
  int status = 0;
  std::string body;
  std::map<std::string, std::string> headers;
};

/// Sends one request on a new connection; `token` empty sends no Authorization header.
inline TestReply http_request(unsigned short port, const std::string& method,
                              const std::string& target, const std::string& body = {},
                              const std::string& token = kTestToken,
                              const std::string& content_type = "application/json") {
  namespace http = boost::beast::http;
  boost::asio::io_context io;
  boost::asio::ip::tcp::socket socket(io);
  socket.connect({boost::asio::ip::make_address("127.0.0.1"), port});
  http::request<http::string_body> request(http::string_to_verb(method), target, 11);
  request.set(http::field::host, "127.0.0.1");
  if (!token.empty()) request.set(http::field::authorization, "Bearer " + token);
  if (!body.empty()) request.set(http::field::content_type, content_type);
  request.body() = body;
  request.prepare_payload();
  http::write(socket, request);
  boost::beast::flat_buffer buffer;
  http::response_parser<http::string_body> parser;
  parser.body_limit(64 << 20);
  http::read(socket, buffer, parser);
  TestReply reply;
  reply.status = static_cast<int>(parser.get().result_int());
  reply.body = parser.get().body();
  for (const auto& field : parser.get())
    reply.headers[std::string(field.name_string())] = std::string(field.value());
  return reply;
}

}  // namespace flexcast::cell::testing
