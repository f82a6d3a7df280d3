#pragma once
// A simulated device served over Modbus TCP: Asio accepts and waits for readable sockets,
// libmodbus decodes each request and encodes the reply; the device checks it against its
// register table. A 20 ms tick runs the device's model between requests (shot ends, watchdog).
//
//   accept ─► wait readable ─► modbus_receive ─► serve_request ─► reply / exception / (dropped)
//                 ▲                                                  │
//                 └──────────────────────────────────────────────────┘

#include <modbus.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <cstdint>
#include <memory>
#include <string>
#include <system_error>

#include "sim/modbus/modbus_device.h"
#include "sim/sim_clock.h"

namespace flexcast::sim {

/// Answers one decoded request (function 3, 6 or 16; others get exception 1) on `ctx`.
void serve_request(modbus_t* ctx, modbus_mapping_t* mapping, const std::uint8_t* request,
                   int length, ModbusDevice& device, const SimTime& now);

/// One device on one TCP port.
class ModbusTcpServer {
 public:
  /// Prepares the server; nothing listens until open().
  ModbusTcpServer(boost::asio::io_context& io, const SimClock& clock, ModbusDevice& device);
  ~ModbusTcpServer();
  ModbusTcpServer(const ModbusTcpServer&) = delete;
  ModbusTcpServer& operator=(const ModbusTcpServer&) = delete;

  /// Listens on host:port (port 0 picks a free one); returns the system error if any.
  std::error_code open(const std::string& host, std::uint16_t port);
  /// The port actually listened on.
  std::uint16_t port() const { return port_; }
  /// Starts accepting and ticking.
  void start();

 private:
  void accept();
  void wait(std::shared_ptr<boost::asio::ip::tcp::socket> socket);
  void tick();

  const SimClock& clock_;
  ModbusDevice& device_;
  boost::asio::ip::tcp::acceptor acceptor_;
  boost::asio::steady_timer tick_timer_;
  modbus_t* ctx_ = nullptr;
  modbus_mapping_t* mapping_ = nullptr;
  std::uint16_t port_ = 0;
};

}  // namespace flexcast::sim
