// API latency at a steady request rate with the event stream open (issue 16's bench):
//
//   client thread: every 1/rate s ─► one request on a keep-alive connection ─► latency from the
//                  time it was due (so a slow reply also delays, and is charged to, the next)
//   WebSocket thread: reads /api/events all along
//   cell: the in-process MiniCell behind the real ApiServer emitting `--events-per-s` events, or
//         a running celld (--url, --token-file; run a batch on it to make events)
//
// Prints p50/p99/max in ms as one JSON line. Never run by ctest.
#include <sys/socket.h>
#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <iostream>
#include <thread>

#include "cell/api/api_token.h"
#include "tests/cell/api/api_test_server.h"

namespace {

using namespace flexcast::cell;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = boost::asio::ip::tcp;
using clock_type = std::chrono::steady_clock;

struct Target {
  std::string host = "127.0.0.1";
  unsigned short port = 0;
  std::string token;
};

/// Reads events from `ws` until `stop` (or the socket is shut down); counts them.
void read_events(beast::websocket::stream<tcp::socket>& ws, const Target& t,
                 std::atomic<bool>& stop, std::atomic<long>& events) {
  ws.next_layer().connect({boost::asio::ip::make_address(t.host), t.port});
  ws.set_option(beast::websocket::stream_base::decorator([&](beast::websocket::request_type& r) {
    r.set(http::field::authorization, "Bearer " + t.token);
  }));
  ws.handshake(t.host, "/api/events");
  beast::flat_buffer buffer;
  beast::error_code ec;
  while (!stop && !ec) {
    ws.read(buffer, ec);
    buffer.clear();
    if (!ec) ++events;
  }
}

/// Emits `per_s` MiniCell events on the server's thread until `stop`.
void pump_events(testing::ApiTestServer& server, double per_s, std::atomic<bool>& stop) {
  if (per_s <= 0) return;
  const auto period = std::chrono::duration<double>(1.0 / per_s);
  auto next = clock_type::now();
  long n = 0;
  while (!stop) {
    next += std::chrono::duration_cast<clock_type::duration>(period);
    std::this_thread::sleep_until(next);
    server.on_cell([&] {
      server.cell().emit(
          {{"type", "shot"}, {"shot_id", ++n}, {"state", "done"}, {"dispensed_ml", 20.0}});
      return 0;
    });
  }
}

/// One request on `socket`; false when the connection failed.
bool request(tcp::socket& socket, beast::flat_buffer& buffer, const Target& t, http::verb verb,
             const std::string& target, int& status) {
  http::request<http::string_body> req(verb, target, 11);
  req.set(http::field::host, t.host);
  req.set(http::field::authorization, "Bearer " + t.token);
  req.keep_alive(true);
  req.prepare_payload();
  beast::error_code ec;
  http::write(socket, req, ec);
  if (ec) return false;
  http::response<http::string_body> res;
  http::read(socket, buffer, res, ec);
  status = static_cast<int>(res.result_int());
  return !ec;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * (v.size() - 1) + 0.5))];
}

/// Requests of the mix at `rate` per second for `seconds` on one keep-alive connection; each
/// one's latency in ms from the time it was due. `failures` counts the unexpected replies.
std::vector<double> measure_requests(const Target& t, double rate, double seconds, int& failures) {
  boost::asio::io_context io;
  tcp::socket socket(io);
  socket.connect({boost::asio::ip::make_address(t.host), t.port});
  beast::flat_buffer buffer;
  const std::pair<http::verb, const char*> mix[] = {
      {http::verb::get, "/api/status"}, {http::verb::get, "/api/prompts"},
      {http::verb::get, "/api/status"}, {http::verb::get, "/api/devices"},
      {http::verb::get, "/api/status"}, {http::verb::post, "/api/commands/unhold"},  // 409
      {http::verb::get, "/api/status"}, {http::verb::get, "/metrics"}};
  const auto period =
      std::chrono::duration_cast<clock_type::duration>(std::chrono::duration<double>(1.0 / rate));
  const long total = static_cast<long>(rate * seconds);
  std::vector<double> latency_ms;
  latency_ms.reserve(total);
  auto due = clock_type::now();
  for (long i = 0; i < total; ++i) {
    due += period;
    std::this_thread::sleep_until(due);
    int status = 0;
    const auto& [verb, target] = mix[i % std::size(mix)];
    if (!request(socket, buffer, t, verb, target, status) || (status != 200 && status != 409))
      ++failures;
    latency_ms.push_back(
        std::chrono::duration<double, std::milli>(clock_type::now() - due).count());
  }
  return latency_ms;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"API latency p50/p99 at a steady request rate with the event stream open"};
  double rate = 100, seconds = 20, events_per_s = 50;
  std::string url_host, token_file;
  unsigned short url_port = 0;
  app.add_option("--rate", rate, "requests per second")->capture_default_str();
  app.add_option("--seconds", seconds, "how long to measure")->capture_default_str();
  app.add_option("--events-per-s", events_per_s, "MiniCell events per second (in-process cell)")
      ->capture_default_str();
  app.add_option("--host", url_host, "a running celld's host (default: an in-process MiniCell)");
  app.add_option("--port", url_port, "a running celld's port");
  app.add_option("--token-file", token_file, "the running celld's token file");
  CLI11_PARSE(app, argc, argv);

  std::unique_ptr<testing::ApiTestServer> server;
  Target t;
  if (url_port == 0) {
    server = std::make_unique<testing::ApiTestServer>();
    t.port = server->port();
    t.token = testing::kTestToken;
  } else {
    t.host = url_host.empty() ? "127.0.0.1" : url_host;
    t.port = url_port;
    std::error_code ec;
    t.token = read_token_file(token_file, ec);
    if (ec) {
      std::cerr << "cannot read the token file " << token_file << "\n";
      return 1;
    }
  }
  std::atomic<bool> stop{false};
  std::atomic<long> events{0};
  boost::asio::io_context ws_io;
  beast::websocket::stream<tcp::socket> ws(ws_io);
  std::thread reader([&] { read_events(ws, t, stop, events); });
  std::thread emitter([&] {
    if (server) pump_events(*server, events_per_s, stop);
  });

  int failures = 0;
  const std::vector<double> latency_ms = measure_requests(t, rate, seconds, failures);
  const long total = static_cast<long>(latency_ms.size());
  stop = true;
  emitter.join();
  ::shutdown(ws.next_layer().native_handle(), SHUT_RDWR);  // ends the reader's blocking read
  reader.join();
  const nlohmann::json result = {
      {"rate_per_s", rate},
      {"requests", total},
      {"failures", failures},
      {"events_received", events.load()},
      {"p50_ms", percentile(latency_ms, 0.50)},
      {"p99_ms", percentile(latency_ms, 0.99)},
      {"max_ms", percentile(latency_ms, 1.0)},
      {"cell",
       server ? "in-process MiniCell" : "celld at " + t.host + ":" + std::to_string(t.port)}};
  std::cout << result.dump() << std::endl;
  return failures == 0 ? 0 : 2;
}
