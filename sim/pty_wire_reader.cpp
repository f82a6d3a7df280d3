#include "sim/pty_wire_reader.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <utility>

namespace flexcast::sim {

PtyWireReader::PtyWireReader(boost::asio::io_context& io,
                             boost::asio::posix::stream_descriptor& master, std::size_t chunk_bytes,
                             double byte_time_s, Handler on_bytes)
    : master_(master),
      chunk_bytes_(chunk_bytes),
      byte_time_(byte_time_s),
      on_bytes_(std::move(on_bytes)),
      timer_(io) {}

void PtyWireReader::start() {
  wait_readable();
}

void PtyWireReader::wait_readable() {
  master_.async_wait(boost::asio::posix::stream_descriptor::wait_read,
                     [this](const boost::system::error_code& ec) {
                       if (!ec) on_readable(false);
                     });
}

// `continuous`: called right after a chunk was delivered. Bytes already waiting then were on
// the wire back to back, so the next chunk starts when the last one ended, not at wake-up time.
void PtyWireReader::on_readable(bool continuous) {
  std::string bytes(chunk_bytes_, '\0');
  const ssize_t n = ::read(master_.native_handle(), bytes.data(), bytes.size());
  if (n <= 0) {
    if (n < 0 && errno == EAGAIN) {
      wait_readable();
    } else {  // no slave open (EIO): look again shortly
      timer_.expires_after(std::chrono::milliseconds(20));
      timer_.async_wait([this](const boost::system::error_code& ec) {
        if (!ec) wait_readable();
      });
    }
    return;
  }
  bytes.resize(static_cast<std::size_t>(n));
  const auto now = std::chrono::steady_clock::now();
  const auto start = continuous ? wire_free_ : std::max(wire_free_, now);
  wire_free_ =
      start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(byte_time_ * n);
  timer_.expires_at(wire_free_);
  timer_.async_wait([this, bytes = std::move(bytes)](const boost::system::error_code& ec) {
    if (ec) return;
    on_bytes_(bytes, wire_free_);
    on_readable(true);
  });
}

}  // namespace flexcast::sim
