#include "sim/printer/printer_port.h"

#include "sim/raw_pty.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>

namespace flexcast::sim {
namespace {

constexpr std::size_t kChunkBytes = 64;  // bytes delivered per wake-up (5.6 ms at 115200)

std::error_code last_error() {
  return {errno, std::system_category()};
}

}  // namespace

PrinterPort::PrinterPort(boost::asio::io_context& io, const SimClock& clock,
                         const PrinterPortOptions& options)
    : clock_(clock),
      options_(options),
      printer_(options.printer),
      master_(io),
      reader_(io, master_, kChunkBytes, 10.0 / options.baud,
              [this](const std::string& bytes, std::chrono::steady_clock::time_point arrived) {
                printer_.receive(bytes, clock_.at(arrived).device_s());
                pump();
              }),
      tx_timer_(io),
      event_timer_(io) {}

PrinterPort::~PrinterPort() {
  if (master_.is_open()) {
    boost::system::error_code ignored;
    master_.close(ignored);
  }
  if (slave_fd_ >= 0) ::close(slave_fd_);
  if (log_) std::fclose(log_);
}

std::error_code PrinterPort::open() {
  RawPty pty;
  const std::error_code ec = open_raw_pty(pty, options_.link_path);
  master_fd_ = pty.master_fd;
  slave_fd_ = pty.slave_fd;
  pty_path_ = pty.path;
  if (ec) return ec;
  master_.assign(master_fd_);
  if (!options_.executed_log.empty()) {
    log_ = std::fopen(options_.executed_log.c_str(), "a");
    if (!log_) return last_error();
  }
  return {};
}

void PrinterPort::start() {
  printer_.advance(clock_.now().device_s());
  pump();
  reader_.start();
}

void PrinterPort::pump() {
  std::string out = printer_.take_output();
  if (!out.empty()) {
    tx_pending_ += out;
    if (!tx_busy_) send_next_chunk();
  }
  const auto executed = printer_.take_executed();
  if (log_ && !executed.empty()) {
    for (const std::string& line : executed) {
      std::fwrite(line.data(), 1, line.size(), log_);
      std::fputc('\n', log_);
    }
    std::fflush(log_);
  }
  schedule_event();
}

void PrinterPort::schedule_event() {
  const double next = printer_.next_event_s();
  if (!std::isfinite(next)) {
    if (next_event_ != std::chrono::steady_clock::time_point{}) event_timer_.cancel();
    next_event_ = {};
    return;
  }
  const auto at = clock_.wall_point(next);
  if (at == next_event_) return;
  next_event_ = at;
  event_timer_.expires_at(at);
  event_timer_.async_wait([this](const boost::system::error_code& ec) {
    if (ec) return;
    next_event_ = {};
    printer_.advance(clock_.now().device_s());
    pump();
  });
}

void PrinterPort::send_next_chunk() {
  if (tx_pending_.empty()) {
    tx_busy_ = false;
    return;
  }
  tx_busy_ = true;
  const std::size_t n = std::min(tx_pending_.size(), kChunkBytes);
  std::string chunk = tx_pending_.substr(0, n);
  tx_pending_.erase(0, n);
  const auto now = std::chrono::steady_clock::now();
  const auto byte_time = std::chrono::duration<double>(10.0 / options_.baud);
  tx_wire_free_ = std::max(tx_wire_free_, now) +
                  std::chrono::duration_cast<std::chrono::steady_clock::duration>(byte_time * n);
  tx_timer_.expires_at(tx_wire_free_);
  tx_timer_.async_wait([this, chunk = std::move(chunk)](const boost::system::error_code& ec) {
    if (ec) return;
    // A full pty buffer (no host reading) loses the bytes, like a UART nobody listens to.
    [[maybe_unused]] const ssize_t written = ::write(master_fd_, chunk.data(), chunk.size());
    send_next_chunk();
  });
}

}  // namespace flexcast::sim
