// The API server over real loopback sockets: the token on every route and on the WebSocket
// upgrade, 413 for a large body, the event stream, and clients that stall or fall behind not
// holding up anyone else.
#include "cell/api/http_server.h"

#include <gtest/gtest.h>

#include <boost/beast/websocket.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>

#include "tests/cell/api/api_test_server.h"
#include "tests/cell/api/job_folder.h"

namespace flexcast::cell {
namespace {

using nlohmann::json;
using testing::ApiTestServer;
using testing::http_request;
using testing::JobFolder;
using testing::kTestToken;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = boost::asio::ip::tcp;

/// A WebSocket client of /api/events.
struct EventClient {
  boost::asio::io_context io;
  websocket::stream<tcp::socket> ws{io};
  beast::flat_buffer buffer;
  /// Connects and upgrades; the handshake's error (with the refusal's status) in `ec`.
  void connect(unsigned short port, const std::string& token, beast::error_code& ec) {
    ws.next_layer().connect({boost::asio::ip::make_address("127.0.0.1"), port});
    ws.set_option(websocket::stream_base::decorator([token](websocket::request_type& request) {
      if (!token.empty()) request.set(beast::http::field::authorization, "Bearer " + token);
    }));
    ws.handshake("127.0.0.1", "/api/events", ec);
  }
  /// Connects the way a browser can: no Authorization header, the token in the subprotocol
  /// offer (`subprotocols`, e.g. "bearer, TOKEN") or in `target`'s query; the reply in `reply`.
  void connect_as_browser(unsigned short port, const std::string& target,
                          const std::string& subprotocols, websocket::response_type& reply,
                          beast::error_code& ec) {
    ws.next_layer().connect({boost::asio::ip::make_address("127.0.0.1"), port});
    ws.set_option(
        websocket::stream_base::decorator([subprotocols](websocket::request_type& request) {
          if (!subprotocols.empty())
            request.set(beast::http::field::sec_websocket_protocol, subprotocols);
        }));
    ws.handshake(reply, "127.0.0.1", target, ec);
  }
  json read() {
    buffer.clear();
    ws.read(buffer);
    return json::parse(beast::buffers_to_string(buffer.data()));
  }
};

TEST(CellApiServer, EveryRouteWantsTheToken) {
  ApiTestServer server;
  for (const char* target :
       {"/api/status", "/api/devices", "/api/prompts", "/metrics", "/nowhere"}) {
    for (const std::string& token : {std::string(), std::string("wrong")}) {
      auto reply = http_request(server.port(), "GET", target, "", token);
      EXPECT_EQ(reply.status, 401) << target;
      EXPECT_EQ(reply.headers["WWW-Authenticate"], "Bearer");
      EXPECT_FALSE(json::parse(reply.body).value("error", "").empty());
    }
  }
  JobFolder job;
  const std::string body =
      json{{"job_dir", job.dir.string()}, {"replicas", 5}, {"molds", 1}}.dump();
  EXPECT_EQ(http_request(server.port(), "POST", "/api/batches", body, "").status, 401);
  EXPECT_EQ(http_request(server.port(), "POST", "/api/batches", body, kTestToken + "x").status,
            401);
  EXPECT_EQ(server.on_cell([&] { return server.cell().changes(); }), 0);
  auto status = http_request(server.port(), "GET", "/api/status");
  EXPECT_EQ(status.status, 200);
  EXPECT_EQ(json::parse(status.body)["state"], "Idle");
  EXPECT_EQ(status.headers["Content-Type"], "application/json");
}

TEST(CellApiServer, BadRequestsOverTheWireChangeNothing) {
  ApiTestServer server;
  JobFolder job;
  const auto malformed = http_request(server.port(), "POST", "/api/batches", "{\"replicas\": 3,");
  EXPECT_EQ(malformed.status, 400);
  EXPECT_EQ(json::parse(malformed.body)["field"], "body");
  const auto bad_value =
      http_request(server.port(), "POST", "/api/batches",
                   json{{"job_dir", job.dir.string()}, {"replicas", 4}, {"molds", -1}}.dump());
  EXPECT_EQ(bad_value.status, 400);
  EXPECT_EQ(json::parse(bad_value.body)["field"], "molds");
  EXPECT_EQ(http_request(server.port(), "GET", "/api/unknown").status, 404);
  EXPECT_EQ(http_request(server.port(), "POST", "/api/commands/hold").status, 409);
  // Just over 1 MiB: 413, and the reply arrives although the server does not read the body.
  std::string big = json{{"job_dir", job.dir.string()}, {"replicas", 4}, {"molds", 1}}.dump();
  big.insert(big.size() - 1, ", \"pad\": \"" + std::string((1 << 20) + 1, 'x') + "\"");
  const auto too_big = http_request(server.port(), "POST", "/api/batches", big);
  EXPECT_EQ(too_big.status, 413);
  EXPECT_EQ(server.on_cell([&] { return server.cell().changes(); }), 0);
  // Exactly at the limit is served (and accepted: the padding is a key the cell ignores).
  std::string at_limit = json{{"job_dir", job.dir.string()}, {"replicas", 4}, {"molds", 1}}.dump();
  const std::string pad_key = ", \"pad\": \"\"";
  at_limit.insert(
      at_limit.size() - 1,
      ", \"pad\": \"" + std::string((1 << 20) - at_limit.size() - pad_key.size(), 'x') + "\"");
  ASSERT_EQ(at_limit.size(), 1u << 20);
  EXPECT_EQ(http_request(server.port(), "POST", "/api/batches", at_limit).status, 201);
  EXPECT_EQ(server.on_cell([&] { return server.cell().changes(); }), 1);
}

TEST(CellApiServer, AWebSocketWithoutTheTokenIsRefused) {
  ApiTestServer server;
  for (const std::string& token : {std::string(), std::string("wrong")}) {
    EventClient client;
    beast::error_code ec;
    client.connect(server.port(), token, ec);
    EXPECT_EQ(ec, websocket::error::upgrade_declined) << ec.message();
    // The refusal itself, as a raw upgrade request sees it.
    boost::asio::io_context io;
    tcp::socket socket(io);
    socket.connect({boost::asio::ip::make_address("127.0.0.1"), server.port()});
    std::string upgrade =
        "GET /api/events HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
        "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n";
    if (!token.empty()) upgrade += "Authorization: Bearer " + token + "\r\n";
    boost::asio::write(socket, boost::asio::buffer(upgrade + "\r\n"));
    beast::flat_buffer buffer;
    beast::http::response<beast::http::string_body> response;
    beast::http::read(socket, buffer, response);
    EXPECT_EQ(response.result_int(), 401u);
  }
  EXPECT_EQ(server.on_cell([&] { return server.cell().subscribers(); }), 1u);  // the server's own
  EXPECT_EQ(server.on_cell([&] { return server.server().open_event_streams(); }), 0u);
}

TEST(CellApiServer, ABrowserWebSocketPassesTheTokenAsSubprotocolOrQuery) {
  ApiTestServer server;
  {
    EventClient client;
    websocket::response_type reply;
    beast::error_code ec;
    client.connect_as_browser(server.port(), "/api/events", "bearer, " + kTestToken, reply, ec);
    ASSERT_FALSE(ec) << ec.message();
    // The reply selects the subprotocol a browser requires, and never echoes the token.
    EXPECT_EQ(reply[beast::http::field::sec_websocket_protocol], "bearer");
    EXPECT_EQ(client.read()["type"], "hello");
  }
  {
    EventClient client;
    websocket::response_type reply;
    beast::error_code ec;
    client.connect_as_browser(server.port(), "/api/events?token=" + kTestToken, "", reply, ec);
    ASSERT_FALSE(ec) << ec.message();
    EXPECT_EQ(reply.count(beast::http::field::sec_websocket_protocol), 0u);
    EXPECT_EQ(client.read()["type"], "hello");
  }
  // Wrong tokens in either place, the token offered without "bearer" ahead of it, and the query
  // token on a route other than the event stream are refused.
  const std::vector<std::pair<std::string, std::string>> refused = {
      {"/api/events", "bearer, " + kTestToken + "x"},
      {"/api/events", kTestToken},
      {"/api/events?token=" + kTestToken.substr(1), ""},
      {"/api/events?tokens=" + kTestToken, ""}};
  for (const auto& [target, subprotocols] : refused) {
    EventClient client;
    websocket::response_type reply;
    beast::error_code ec;
    client.connect_as_browser(server.port(), target, subprotocols, reply, ec);
    EXPECT_EQ(ec, websocket::error::upgrade_declined) << target << " | " << subprotocols;
  }
  EXPECT_EQ(http_request(server.port(), "GET", "/api/status?token=" + kTestToken, "", "").status,
            401);
}

TEST(CellApiServer, AWebSocketReceivesTheEventsInOrder) {
  ApiTestServer server;
  JobFolder job;
  EventClient client;
  beast::error_code ec;
  client.connect(server.port(), kTestToken, ec);
  ASSERT_FALSE(ec) << ec.message();
  const json hello = client.read();
  EXPECT_EQ(hello["type"], "hello");
  EXPECT_EQ(hello["status"]["state"], "Idle");
  ASSERT_EQ(http_request(server.port(), "POST", "/api/batches",
                         json{{"job_dir", job.dir.string()}, {"replicas", 1}, {"molds", 1}}.dump())
                .status,
            201);
  ASSERT_EQ(http_request(server.port(), "POST", "/api/commands/start").status, 200);
  const json batch = client.read();
  EXPECT_EQ(batch["type"], "batch");
  EXPECT_EQ(batch["batch"]["target"], 1);
  const json state = client.read();
  EXPECT_EQ(state["type"], "state");
  EXPECT_EQ(state["state"], "Execute");
  const json prompt = client.read();
  EXPECT_EQ(prompt["type"], "prompt");
  EXPECT_EQ(prompt["kind"], "prepare");
  const std::string id = prompt["id"];
  ASSERT_EQ(
      http_request(server.port(), "POST", "/api/prompts/" + id, R"({"answer":"confirm"})").status,
      200);
  EXPECT_EQ(client.read()["type"], "prompt_closed");
  EXPECT_EQ(client.read()["kind"], "demold");
  const auto metrics = http_request(server.port(), "GET", "/metrics");
  EXPECT_NE(metrics.body.find("flexcast_api_event_streams 1\n"), std::string::npos) << metrics.body;
  EXPECT_NE(metrics.body.find("flexcast_api_requests_total{code=\"201\"} 1\n"), std::string::npos);
}

TEST(CellApiServer, AStalledClientNeitherBlocksOthersNorStaysForever) {
  ApiServerOptions options;
  options.request_timeout = std::chrono::milliseconds(300);
  ApiTestServer server(options);
  boost::asio::io_context io;
  tcp::socket stalled(io);
  stalled.connect({boost::asio::ip::make_address("127.0.0.1"), server.port()});
  const std::string half = "GET /api/status HTTP/1.1\r\nHost: x\r\nAuthoriz";
  boost::asio::write(stalled, boost::asio::buffer(half));
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(http_request(server.port(), "GET", "/api/status").status, 200);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(250));
  char byte;
  beast::error_code ec;
  stalled.read_some(boost::asio::buffer(&byte, 1), ec);  // returns when the server hangs up
  const auto waited = std::chrono::steady_clock::now() - t0;
  EXPECT_EQ(ec, boost::asio::error::eof) << ec.message();
  EXPECT_GE(waited, std::chrono::milliseconds(250));
  EXPECT_LT(waited, std::chrono::seconds(3));
  const auto metrics = http_request(server.port(), "GET", "/metrics");
  EXPECT_NE(metrics.body.find("flexcast_api_timeouts_total 1\n"), std::string::npos)
      << metrics.body;
}

TEST(CellApiServer, AnEventStreamThatFallsBehindIsClosedNotWaitedFor) {
  ApiServerOptions options;
  options.max_queued_events = 8;
  ApiTestServer server(options);
  EventClient lagging;
  beast::error_code ec;
  lagging.connect(server.port(), kTestToken, ec);
  ASSERT_FALSE(ec);
  // 64 MiB of events that the client never reads: the socket buffers fill, the queue grows.
  const std::string payload(256 * 1024, 'e');
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 256; ++i)
    server.on_cell([&] {
      server.cell().emit({{"type", "flood"}, {"n", i}, {"payload", payload}});
    });
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5));
  EXPECT_EQ(server.on_cell([&] { return server.server().open_event_streams(); }), 0u);
  const auto metrics = http_request(server.port(), "GET", "/metrics");
  EXPECT_NE(metrics.body.find("flexcast_api_slow_streams_closed_total 1\n"), std::string::npos)
      << metrics.body;
}

TEST(CellApiServer, KeepAliveServesSeveralRequestsOnOneConnection) {
  ApiTestServer server;
  namespace http = beast::http;
  boost::asio::io_context io;
  tcp::socket socket(io);
  socket.connect({boost::asio::ip::make_address("127.0.0.1"), server.port()});
  beast::flat_buffer buffer;
  for (const char* target : {"/api/status", "/api/devices", "/api/prompts", "/api/nothing"}) {
    http::request<http::string_body> request(http::verb::get, target, 11);
    request.set(http::field::authorization, "Bearer " + kTestToken);
    http::write(socket, request);
    http::response<http::string_body> response;
    http::read(socket, buffer, response);
    EXPECT_EQ(response.result_int(), std::string(target) == "/api/nothing" ? 404u : 200u);
    EXPECT_TRUE(response.keep_alive());
  }
}

TEST(CellApiServer, StartFailsWithoutATokenOrOnABusyPort) {
  boost::asio::io_context io;
  testing::MiniCell cell;
  ApiServer no_token(io, cell, ApiServerOptions{});
  boost::system::error_code ec;
  no_token.start(ec);
  EXPECT_TRUE(ec);
  ApiServerOptions options;
  options.token = "t";
  options.port = 0;
  ApiServer first(io, cell, options);
  first.start(ec);
  ASSERT_FALSE(ec);
  options.port = first.port();
  ApiServer second(io, cell, options);
  second.start(ec);
  EXPECT_EQ(ec, boost::asio::error::address_in_use);
}

TEST(CellApiServer, ListenAddressesParse) {
  ApiServerOptions options;
  EXPECT_TRUE(parse_listen_address("0.0.0.0:9000", options));
  EXPECT_EQ(options.listen_address, "0.0.0.0");
  EXPECT_EQ(options.port, 9000);
  EXPECT_TRUE(parse_listen_address("[::1]:8480", options));
  EXPECT_EQ(options.listen_address, "::1");
  for (const char* bad :
       {"127.0.0.1", "127.0.0.1:", ":80", "localhost:80", "1.2.3.4:70000", "1.2.3.4:8x"})
    EXPECT_FALSE(parse_listen_address(bad, options)) << bad;
}

}  // namespace
}  // namespace flexcast::cell
