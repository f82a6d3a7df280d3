#pragma once
// Internal to the API server: where the upgrade request of the event stream (/api/events) may
// carry the bearer token. A browser's WebSocket cannot set an Authorization header, so besides
// `Authorization: Bearer TOKEN` the stream accepts the two standard places a browser can fill:
//
//   new WebSocket(url, ["bearer", TOKEN])  ─► Sec-WebSocket-Protocol: bearer, TOKEN
//                                             (the reply selects the subprotocol "bearer" only;
//                                             the token is never echoed)
//   new WebSocket(url + "?token=" + TOKEN) ─► GET /api/events?token=TOKEN
//
// Every comparison is constant-time (tokens_equal). Other routes take the header only.

#include <string_view>

namespace flexcast::cell::detail {

/// Where an event-stream upgrade presented the server's token.
enum class TokenCarrier { kNone, kHeader, kSubprotocol, kQuery };

/// The subprotocol a browser offers ahead of the token, and the one the reply selects.
inline constexpr std::string_view kBearerSubprotocol = "bearer";

/// The token's carrier in an upgrade request to /api/events: its Authorization header value,
/// its Sec-WebSocket-Protocol header value and its request target; kNone when none carries
/// `token`.
TokenCarrier event_stream_token(std::string_view authorization, std::string_view subprotocols,
                                std::string_view target, std::string_view token);

/// The value of `name` in the query of a request target ("" when absent; no decoding: tokens
/// are hex).
std::string_view query_value(std::string_view target, std::string_view name);

}  // namespace flexcast::cell::detail
