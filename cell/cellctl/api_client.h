#pragma once
// cellctl's HTTP client of the cell API: one request per connection, synchronous for the caller,
// with one deadline over connect, write and read (Beast on a private io_context).
//
//   parse URL ─► resolve ─► connect ─► write request ─► read reply ─► ClientReply
//        └─ any step failing or past the deadline ─► ClientReply.failure (no reply)

#include <chrono>
#include <string>

namespace flexcast::cell {

/// What went wrong below HTTP.
enum class ClientFailure {
  kNone,        ///< a reply arrived (any status)
  kBadUrl,      ///< the URL is not http://HOST[:PORT][/PREFIX]
  kConnect,     ///< the host cannot be resolved or refuses the connection
  kTimeout,     ///< no full reply within the deadline
  kConnection,  ///< the connection broke or the reply is not HTTP
};

/// One reply, or why there is none.
struct ClientReply {
  ClientFailure failure = ClientFailure::kNone;  ///< kNone when a reply arrived
  std::string error;                             ///< with a failure: for people
  int http_status = 0;                           ///< HTTP status of the reply
  std::string body;                              ///< body of the reply
};

/// Where and how to reach the cell.
struct ClientOptions {
  std::string url = "http://127.0.0.1:8480";  ///< the API's base URL
  std::string token;                          ///< bearer token ("" sends none)
  std::chrono::milliseconds timeout{10000};   ///< deadline of one request
};

/// True when `url` is http://HOST[:PORT][/PREFIX], the URLs ApiClient takes.
bool valid_api_url(const std::string& url);

/// A client of the cell API.
class ApiClient {
 public:
  /// A client for `options.url`; nothing connects until a request.
  explicit ApiClient(ClientOptions options);
  /// GET `path` (e.g. "/api/status").
  ClientReply get(const std::string& path) const;
  /// POST `path` with a JSON body.
  ClientReply post(const std::string& path, const std::string& json_body) const;

 private:
  ClientReply request(const char* method, const std::string& path, const std::string& body) const;
  ClientOptions options_;
};

}  // namespace flexcast::cell
