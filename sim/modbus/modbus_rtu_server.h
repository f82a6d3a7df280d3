#pragma once
// Devices on one Modbus RTU line over a pseudo-terminal (19200 8E1 by default; each device has
// its own unit id). Request bytes arrive at the emulated line rate (11 bits a byte); a frame
// ends at its function code's length (or at a 3.5-character silence for other functions); bad
// CRCs and unknown unit ids get no answer, as on a real bus. libmodbus encodes the replies.
//
//   pty ─► read ─► wait n×11/baud ─► buffer ─► complete frame? ─► CRC ok? ─► unit known? ─► reply
//                                        └── silence 3.5 chars: end of frame / drop partial

#include <modbus.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/posix/stream_descriptor.hpp>
#include <boost/asio/steady_timer.hpp>
#include <cstdint>
#include <map>
#include <string>
#include <system_error>
#include <vector>

#include "sim/modbus/modbus_device.h"
#include "sim/pty_wire_reader.h"
#include "sim/sim_clock.h"

namespace flexcast::sim {

/// A Modbus RTU line on a pty serving several devices by unit id.
class ModbusRtuServer {
 public:
  /// Prepares the line; `baud` is the emulated rate (8E1: 11 bits a byte).
  ModbusRtuServer(boost::asio::io_context& io, const SimClock& clock, int baud = 19200);
  ~ModbusRtuServer();
  ModbusRtuServer(const ModbusRtuServer&) = delete;
  ModbusRtuServer& operator=(const ModbusRtuServer&) = delete;

  /// Serves `device` as unit `unit_id` (1..247).
  void add_device(int unit_id, ModbusDevice& device);
  /// Creates the pty (raw) and the symlink `link_path` ("" = none).
  std::error_code open(const std::string& link_path);
  /// Path of the pty slave a client opens.
  const std::string& pty_path() const { return pty_path_; }
  /// Starts serving.
  void start();
  /// Frames dropped for a bad CRC.
  std::uint64_t crc_errors() const { return crc_errors_; }

 private:
  void take_frames();
  void dispatch(const std::vector<std::uint8_t>& frame);

  const SimClock& clock_;
  int baud_;
  std::map<int, ModbusDevice*> devices_;
  int master_fd_ = -1;
  int slave_fd_ = -1;
  std::string pty_path_;
  boost::asio::posix::stream_descriptor master_;
  PtyWireReader reader_;  // of master_: request bytes at the line rate
  boost::asio::steady_timer silence_timer_;
  std::chrono::steady_clock::time_point rx_wire_free_{};  // when the last byte read arrived
  std::vector<std::uint8_t> buffer_;
  modbus_t* ctx_ = nullptr;
  modbus_mapping_t* mapping_ = nullptr;
  std::uint64_t crc_errors_ = 0;
};

}  // namespace flexcast::sim
