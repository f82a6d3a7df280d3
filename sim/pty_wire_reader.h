#pragma once
// What a host writes to a simulated device's pty, delivered at the pace of a real serial line:
// a pty hands bytes over at once, a UART at one byte per `byte_time_s` (bits a byte / baud).
//
//   wait readable ─► read ≤ chunk_bytes ─► the wire is busy until max(now, end of the last
//        ▲                                   chunk) + n × byte time (back to back when the
//        │                                   bytes were already waiting)
//        └── deliver (bytes, arrival time) when that time comes ◄─┘
//   nothing to read: wait again; no host on the slave end (EIO): look again in 20 ms

#include <boost/asio/io_context.hpp>
#include <boost/asio/posix/stream_descriptor.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <cstddef>
#include <functional>
#include <string>

namespace flexcast::sim {

/// Reads a pty's master end in chunks and delivers each when its last byte would have arrived.
class PtyWireReader {
 public:
  /// Receives a chunk and the time its last byte arrived on the emulated wire.
  using Handler =
      std::function<void(const std::string& bytes, std::chrono::steady_clock::time_point arrived)>;

  /// A reader of `master` (the pty's master end, which must outlive it) in chunks of up to
  /// `chunk_bytes`, each byte taking `byte_time_s` seconds; `on_bytes` runs on `io`.
  PtyWireReader(boost::asio::io_context& io, boost::asio::posix::stream_descriptor& master,
                std::size_t chunk_bytes, double byte_time_s, Handler on_bytes);

  /// Starts reading (once `master` is open).
  void start();

 private:
  void wait_readable();
  void on_readable(bool continuous);

  boost::asio::posix::stream_descriptor& master_;
  std::size_t chunk_bytes_;
  std::chrono::duration<double> byte_time_;
  Handler on_bytes_;
  boost::asio::steady_timer timer_;
  std::chrono::steady_clock::time_point wire_free_{};
};

}  // namespace flexcast::sim
