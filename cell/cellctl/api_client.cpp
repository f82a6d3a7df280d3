#include "cell/cellctl/api_client.h"

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <optional>

namespace flexcast::cell {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = asio::ip::tcp;

namespace {

struct Url {
  std::string host, port, prefix;
};

std::optional<Url> parse_url(const std::string& url) {
  constexpr std::string_view kScheme = "http://";
  if (url.rfind(kScheme, 0) != 0) return std::nullopt;
  const std::string rest = url.substr(kScheme.size());
  const auto slash = rest.find('/');
  const std::string authority = rest.substr(0, slash);
  Url parsed;
  parsed.prefix = slash == std::string::npos ? "" : rest.substr(slash);
  while (!parsed.prefix.empty() && parsed.prefix.back() == '/') parsed.prefix.pop_back();
  const auto bracket = authority.rfind(']');
  const auto colon = authority.rfind(':');
  if (colon != std::string::npos && (bracket == std::string::npos || colon > bracket)) {
    parsed.host = authority.substr(0, colon);
    parsed.port = authority.substr(colon + 1);
  } else {
    parsed.host = authority;
    parsed.port = "80";
  }
  if (parsed.host.size() > 2 && parsed.host.front() == '[' && parsed.host.back() == ']')
    parsed.host = parsed.host.substr(1, parsed.host.size() - 2);
  if (parsed.host.empty() || parsed.port.empty() ||
      parsed.port.find_first_not_of("0123456789") != std::string::npos)
    return std::nullopt;
  return parsed;
}

ClientReply failure(ClientFailure kind, std::string error) {
  ClientReply reply;
  reply.failure = kind;
  reply.error = std::move(error);
  return reply;
}

}  // namespace

bool valid_api_url(const std::string& url) {
  return parse_url(url).has_value();
}

ApiClient::ApiClient(ClientOptions options) : options_(std::move(options)) {}

ClientReply ApiClient::get(const std::string& path) const {
  return request("GET", path, "");
}

ClientReply ApiClient::post(const std::string& path, const std::string& json_body) const {
  return request("POST", path, json_body);
}

ClientReply ApiClient::request(const char* method, const std::string& path,
                               const std::string& body) const {
  const auto url = parse_url(options_.url);
  if (!url) return failure(ClientFailure::kBadUrl, options_.url + " is not http://HOST[:PORT]");
  asio::io_context io;
  beast::tcp_stream stream(io);
  http::request<http::string_body> req(http::string_to_verb(method), url->prefix + path, 11);
  req.set(http::field::host, url->host);
  req.set(http::field::user_agent, "cellctl");
  if (!options_.token.empty()) req.set(http::field::authorization, "Bearer " + options_.token);
  if (req.method() == http::verb::post) req.set(http::field::content_type, "application/json");
  req.body() = body;
  req.prepare_payload();
  req.keep_alive(false);

  beast::flat_buffer buffer;
  http::response_parser<http::string_body> parser;
  parser.body_limit(64u << 20);
  beast::error_code failed;
  const char* step = "connect to";
  tcp::resolver resolver(io);
  resolver.async_resolve(
      url->host, url->port, [&](beast::error_code ec, tcp::resolver::results_type found) {
        if (ec) return void(failed = ec);
        stream.expires_after(options_.timeout);
        stream.async_connect(found, [&](beast::error_code ec, const tcp::endpoint&) {
          if (ec) return void(failed = ec);
          step = "send to";
          http::async_write(stream, req, [&](beast::error_code ec, std::size_t) {
            if (ec) return void(failed = ec);
            step = "read the reply of";
            http::async_read(stream, buffer, parser,
                             [&](beast::error_code ec, std::size_t) { failed = ec; });
          });
        });
      });
  io.run();
  const std::string where = std::string(step) + " " + options_.url;
  if (failed == beast::error::timeout)
    return failure(
        ClientFailure::kTimeout,
        "no reply within " + std::to_string(options_.timeout.count()) + " ms: cannot " + where);
  if (failed && std::string(step) == "connect to")
    return failure(ClientFailure::kConnect,
                   "cannot " + where + ": " + failed.message() + " (is celld running? see --url)");
  if (failed)
    return failure(ClientFailure::kConnection, "cannot " + where + ": " + failed.message());
  ClientReply reply;
  reply.http_status = static_cast<int>(parser.get().result_int());
  reply.body = parser.get().body();
  return reply;
}

}  // namespace flexcast::cell
