#pragma once
// The bearer token of the cell's API, shared by celld (which writes it) and cellctl (which reads
// it). The token lives in a file of its own, mode 0600, by default STATE_DIR/token.
//
//   celld: token file configured? ── yes ──► read it (error if missing or empty)
//                                  └─ no ──► STATE_DIR/token exists? ── yes ──► read it
//                                                                     └─ no ──► write 32 random
//                                                                     bytes (hex), 0600
//   cellctl: --token-file, else $FLEXCAST_TOKEN, else STATE_DIR/token

#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>

namespace flexcast::cell {

/// The state directory when none is given: $FLEXCAST_STATE_DIR, else /var/lib/flexcast (the
/// default of celld's configuration, config/cell_config.h).
std::filesystem::path default_state_dir();

/// The token file inside a state directory (STATE_DIR/token).
std::filesystem::path token_path_in(const std::filesystem::path& state_dir);

/// Reads a token file: its first line without surrounding blanks; `ec` set (and "" returned)
/// when the file cannot be read or holds no token.
std::string read_token_file(const std::filesystem::path& path, std::error_code& ec);

/// The token celld serves with: `configured_file` when not empty (it must exist), else the state
/// directory's token file, created with a fresh random token (mode 0600, the directory made if
/// needed) when it does not exist. `ec` set on failure, with "" returned.
std::string load_or_create_token(const std::filesystem::path& configured_file,
                                 const std::filesystem::path& state_dir, std::error_code& ec);

/// A new random token: 32 bytes from the system's random source, as 64 hex digits.
std::string random_token(std::error_code& ec);

/// Compares a presented token with the expected one in time independent of where they differ.
bool tokens_equal(std::string_view presented, std::string_view expected);

}  // namespace flexcast::cell
