#include "cell/api/event_auth.h"

#include "cell/api/api_token.h"
#include "cell/api/http_session.h"

namespace flexcast::cell::detail {

namespace {

std::string_view trimmed(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
  return text;
}

/// True when the comma-separated offer holds "bearer" followed by the token.
bool subprotocol_carries(std::string_view offers, std::string_view token) {
  bool after_bearer = false;
  bool found = false;
  while (!offers.empty()) {
    const auto comma = offers.find(',');
    const std::string_view item = trimmed(offers.substr(0, comma));
    offers = comma == std::string_view::npos ? std::string_view() : offers.substr(comma + 1);
    // Every item is compared, so the time does not depend on where the token sits.
    if (after_bearer && tokens_equal(item, token)) found = true;
    after_bearer = item == kBearerSubprotocol;
  }
  return found;
}

}  // namespace

std::string_view query_value(std::string_view target, std::string_view name) {
  const auto question = target.find('?');
  if (question == std::string_view::npos) return {};
  std::string_view query = target.substr(question + 1);
  query = query.substr(0, query.find('#'));
  while (!query.empty()) {
    const auto amp = query.find('&');
    const std::string_view pair = query.substr(0, amp);
    query = amp == std::string_view::npos ? std::string_view() : query.substr(amp + 1);
    const auto eq = pair.find('=');
    if (pair.substr(0, eq) == name)
      return eq == std::string_view::npos ? std::string_view() : pair.substr(eq + 1);
  }
  return {};
}

TokenCarrier event_stream_token(std::string_view authorization, std::string_view subprotocols,
                                std::string_view target, std::string_view token) {
  if (authorised(authorization, token)) return TokenCarrier::kHeader;
  if (subprotocol_carries(subprotocols, token)) return TokenCarrier::kSubprotocol;
  const std::string_view presented = query_value(target, "token");
  if (!presented.empty() && tokens_equal(presented, token)) return TokenCarrier::kQuery;
  return TokenCarrier::kNone;
}

}  // namespace flexcast::cell::detail
