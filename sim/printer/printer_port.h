#pragma once
// The simulated printer on a pseudo-terminal: emulates the serial line rate in both directions
// (10 bits per byte), feeds MarlinPrinter and logs every executed command.
//
//   host write ─► pty ─► read ≤64 B ─► wait n×10/baud ─► MarlinPrinter::receive ─┐
//   host read  ◄─ pty ◄─ write ≤64 B ◄─ wait n×10/baud ◄─ output ◄─ advance() ◄──┘ (event timer)
//
// The simulator keeps the pty's slave end open itself (in raw mode), so hosts may come and go;
// replies written while no host reads are lost once the pty buffer is full, as on a real UART.

#include <boost/asio/io_context.hpp>
#include <boost/asio/posix/stream_descriptor.hpp>
#include <boost/asio/steady_timer.hpp>
#include <cstdio>
#include <string>
#include <system_error>

#include "sim/printer/marlin_printer.h"
#include "sim/pty_wire_reader.h"
#include "sim/sim_clock.h"

namespace flexcast::sim {

/// Where the port lives and how fast it runs.
struct PrinterPortOptions {
  int baud = 115200;         ///< emulated line rate, bits per second (8N1: 10 bits a byte)
  std::string link_path;     ///< stable symlink to the pty slave ("" = none)
  std::string executed_log;  ///< file receiving every executed command, one per line ("" = none)
  PrinterOptions printer;    ///< the firmware model
};

/// A MarlinPrinter behind a pseudo-terminal, driven by an Asio io_context.
class PrinterPort {
 public:
  /// Prepares the port; nothing is opened until open().
  PrinterPort(boost::asio::io_context& io, const SimClock& clock,
              const PrinterPortOptions& options);
  ~PrinterPort();
  PrinterPort(const PrinterPort&) = delete;
  PrinterPort& operator=(const PrinterPort&) = delete;

  /// Creates the pty, the symlink and the log; returns the first system error.
  std::error_code open();
  /// Starts serving (after open()).
  void start();
  /// Path of the pty slave a host opens (e.g. /dev/pts/7).
  const std::string& pty_path() const { return pty_path_; }
  /// The firmware model (for statistics).
  const MarlinPrinter& printer() const { return printer_; }

 private:
  void pump();
  void schedule_event();
  void send_next_chunk();

  const SimClock& clock_;
  PrinterPortOptions options_;
  MarlinPrinter printer_;
  int master_fd_ = -1;
  int slave_fd_ = -1;
  std::string pty_path_;
  std::FILE* log_ = nullptr;
  boost::asio::posix::stream_descriptor master_;
  PtyWireReader reader_;  // of master_: the host's bytes at the line rate
  boost::asio::steady_timer tx_timer_;
  boost::asio::steady_timer event_timer_;
  std::chrono::steady_clock::time_point tx_wire_free_{};
  std::chrono::steady_clock::time_point next_event_{};
  std::string tx_pending_;
  bool tx_busy_ = false;
};

}  // namespace flexcast::sim
