#pragma once
// A pseudo-terminal in raw mode for a simulated device: the simulator keeps the master side, a
// host opens the slave path (optionally through a stable symlink), as it would a USB serial port.

#include <string>
#include <system_error>

namespace flexcast::sim {

/// The two ends of an open pty.
struct RawPty {
  int master_fd = -1;  ///< the simulator's end, non-blocking
  int slave_fd = -1;   ///< held open so the pty survives hosts closing it
  std::string path;    ///< the slave's device path, e.g. /dev/pts/4
};

/// Opens a pty, puts the slave in raw mode and, if `link_path` is not empty, points a symlink
/// there at it (replacing an old one). On error the fds opened so far are left in `pty` for the
/// caller to close.
std::error_code open_raw_pty(RawPty& pty, const std::string& link_path);

}  // namespace flexcast::sim
