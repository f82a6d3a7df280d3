#include "sim/modbus/modbus_rtu_server.h"

#include "sim/raw_pty.h"

#include <fcntl.h>
#include <unistd.h>

#include <cstdlib>

#include "firmware_protocols/modbus/rtu_frame.h"
#include "sim/modbus/modbus_tcp_server.h"

namespace flexcast::sim {
namespace {

constexpr std::size_t kChunkBytes = 32;
constexpr int kMappedRegisters = 256;

}  // namespace

ModbusRtuServer::ModbusRtuServer(boost::asio::io_context& io, const SimClock& clock, int baud)
    : clock_(clock),
      baud_(baud),
      master_(io),
      reader_(io, master_, kChunkBytes, 11.0 / baud,
              [this](const std::string& bytes, std::chrono::steady_clock::time_point arrived) {
                rx_wire_free_ = arrived;
                buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
                take_frames();
              }),
      silence_timer_(io) {}

ModbusRtuServer::~ModbusRtuServer() {
  if (master_.is_open()) {
    boost::system::error_code ignored;
    master_.close(ignored);
  }
  if (slave_fd_ >= 0) ::close(slave_fd_);
  if (mapping_) modbus_mapping_free(mapping_);
  if (ctx_) modbus_free(ctx_);
}

void ModbusRtuServer::add_device(int unit_id, ModbusDevice& device) {
  devices_[unit_id] = &device;
}

std::error_code ModbusRtuServer::open(const std::string& link_path) {
  ctx_ = modbus_new_rtu("/dev/null", baud_, 'E', 8, 1);  // never connected: we hand it our pty
  mapping_ = modbus_mapping_new(0, 0, kMappedRegisters, 0);
  if (!ctx_ || !mapping_) return std::make_error_code(std::errc::not_enough_memory);
  RawPty pty;
  const std::error_code ec = open_raw_pty(pty, link_path);
  master_fd_ = pty.master_fd;
  slave_fd_ = pty.slave_fd;
  pty_path_ = pty.path;
  if (ec) return ec;
  master_.assign(master_fd_);
  modbus_set_socket(ctx_, master_fd_);
  return {};
}

void ModbusRtuServer::start() {
  reader_.start();
}

void ModbusRtuServer::take_frames() {
  while (!buffer_.empty()) {
    const auto length = modbus::request_length(buffer_);
    if (!length || *length == 0 || buffer_.size() < *length) break;
    std::vector<std::uint8_t> frame(buffer_.begin(), buffer_.begin() + static_cast<long>(*length));
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<long>(*length));
    dispatch(frame);
  }
  if (buffer_.empty()) return;
  // 3.5 characters of silence end a frame of unknown layout, or discard a broken partial one.
  const auto silence = std::chrono::duration<double>(std::max(1.75e-3, 3.5 * 11.0 / baud_));
  silence_timer_.expires_at(
      rx_wire_free_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(silence));
  silence_timer_.async_wait([this](const boost::system::error_code& ec) {
    if (ec || buffer_.empty()) return;
    const auto length = modbus::request_length(buffer_);
    std::vector<std::uint8_t> frame;
    frame.swap(buffer_);
    if (length && *length == 0) dispatch(frame);
  });
}

void ModbusRtuServer::dispatch(const std::vector<std::uint8_t>& frame) {
  if (!modbus::crc_ok(frame)) {
    ++crc_errors_;
    return;
  }
  const auto device = devices_.find(frame[0]);
  if (device == devices_.end()) return;  // another unit's frame (or broadcast): no answer
  modbus_set_slave(ctx_, frame[0]);
  serve_request(ctx_, mapping_, frame.data(), static_cast<int>(frame.size()), *device->second,
                clock_.now());
}

}  // namespace flexcast::sim
