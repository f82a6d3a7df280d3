#pragma once
// A byte link to a serial device. Real ports (USB adapters, UARTs) are opened and configured with
// libserialport; pseudo-terminals and other ttys that libserialport cannot open are opened with
// open() + termios (DESIGN.md). Either way the descriptor goes to one Asio
// posix::stream_descriptor, and everything after the open is shared:
//
//   closed ──open()──► open ──start_reading(h)──► reading ──EOF/EIO──► unplugged (h gets
//     ▲                  │                           │                  kLinkLost once; the link
//     └─────close()──────┴───────────────────────────┘                  never reads again)
//
// Writes are queued and go out in order; write_urgent() puts its bytes ahead of every queued
// write that has not started (for M112). 8 data bits, no parity, 1 stop bit, no flow control.
//
// Every write's `done` runs exactly once, posted: with success when written, kLinkLost when the
// port died, kAborted when close() dropped it. Each open() starts a new generation: a read or
// write that completes after close() belongs to the old one and never touches the new link.

#include <array>
#include <boost/asio/io_context.hpp>
#include <boost/asio/posix/stream_descriptor.hpp>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <system_error>

#include "drivers/device.h"

struct sp_port;

namespace flexcast::drivers {

/// How to open a serial link.
struct SerialLinkOptions {
  std::string port;   ///< device path or usb:VID:PID[:SERIAL] selector (serial_ports.h)
  int baud = 115200;  ///< bits per second; 115200 and 250000 are the printer rates
};

/// Which code path opened the port.
enum class SerialBackend {
  kNone,           ///< not open
  kLibserialport,  ///< a real port, configured by libserialport
  kTermios,        ///< a pty or other tty, configured with termios
};

/// An open serial port with asynchronous reads and ordered writes on one io_context.
class SerialLink {
 public:
  /// Receives bytes as they arrive; called once with an error (kLinkLost) when the port dies.
  using ReadHandler = std::function<void(std::error_code, std::string_view bytes)>;

  /// A closed link whose handlers will run on `io`.
  explicit SerialLink(boost::asio::io_context& io);
  /// Closes the port.
  ~SerialLink();
  SerialLink(const SerialLink&) = delete;
  SerialLink& operator=(const SerialLink&) = delete;

  /// Opens and configures the port (8N1, no flow control, raw) exclusively (an advisory flock
  /// plus TIOCEXCL); kPortInUse when another process holds it (holder_pid() names it if known),
  /// kOpenFailed when it does not exist or refuses the baud rate; error_text() says which.
  std::error_code open(const SerialLinkOptions& options);
  /// Why the last open() failed, for people ("" after success).
  const std::string& error_text() const { return error_text_; }
  /// The process holding the port when open() gave kPortInUse (0 when unknown).
  long holder_pid() const { return holder_pid_; }
  /// True between a successful open() and close() or unplugging.
  bool is_open() const { return descriptor_.is_open() && !unplugged_; }
  /// Which code path opened the port.
  SerialBackend backend() const { return backend_; }
  /// The device path that was opened.
  const std::string& path() const { return path_; }

  /// Starts delivering received bytes to `handler` until close() or unplugging.
  void start_reading(ReadHandler handler);
  /// Queues `bytes` behind every earlier write.
  void write(std::string bytes);
  /// Queues `bytes` ahead of every queued write that has not started; `done` runs once they
  /// are written (or failed).
  void write_urgent(std::string bytes, CompletionHandler done = {});
  /// Bytes queued and not yet written.
  std::size_t queued_bytes() const;
  /// Closes the port; every queued or in-flight write's `done` gets kAborted (posted).
  void close();
  /// Opens so far (a completion of an older generation is ignored).
  std::uint64_t generation() const { return generation_; }

 private:
  struct PendingWrite {
    std::string bytes;
    CompletionHandler done;
    std::size_t written = 0;
  };
  std::error_code open_termios(const std::string& path, int baud);
  std::error_code open_libserialport(const std::string& path, int baud);
  std::error_code fail(std::string text);
  std::error_code lock_exclusive(int fd, const std::string& path);
  void read_more();
  void write_next();
  void on_written(boost::system::error_code ec, std::size_t n);
  void fail_writes(DriverError error);
  void report_unplugged(std::error_code cause);

  boost::asio::io_context& io_;
  boost::asio::posix::stream_descriptor descriptor_;
  sp_port* sp_port_ = nullptr;
  SerialBackend backend_ = SerialBackend::kNone;
  std::string path_;
  std::string error_text_;
  long holder_pid_ = 0;
  ReadHandler read_handler_;
  std::array<char, 4096> read_buffer_{};
  std::deque<PendingWrite> writes_;
  bool writing_ = false;
  bool unplugged_ = false;
  std::uint64_t generation_ = 0;
  std::shared_ptr<bool> alive_ = std::make_shared<bool>(true);
};

}  // namespace flexcast::drivers
