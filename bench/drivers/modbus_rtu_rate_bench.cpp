// Modbus RTU transaction rate of ModbusBus at 19200 baud 8E1, as a fraction of the frame-time
// limit: request and reply bytes at 11 bits each plus the 3.5-character silence after each
// frame. The slave (libmodbus's own server on the master end of a pty) holds every reply for
// the time both frames would take on a real 19200 baud line, so the measured rate shows what
// the bus's thread, posting and libmodbus add on top of the wire. A second run without the
// line emulation gives the bus's own ceiling over a pty.
#include <pty.h>
#include <unistd.h>

#include <algorithm>
#include <boost/asio/io_context.hpp>
#include <chrono>
#include <cstdio>

#include "drivers/modbus/modbus_bus.h"
#include "tests/drivers/helpers/modbus_test_peer.h"

namespace {

using namespace flexcast::drivers;

double measure(int transactions, int registers, int reply_delay_us, int& failures) {
  int master = -1, slave = -1;
  char name[256] = {};
  if (openpty(&master, &slave, name, nullptr, nullptr) != 0) return 0;
  testing::ModbusTestPeer peer;
  peer.start_rtu(master, 1);
  peer.set_reply_delay_us(reply_delay_us);
  boost::asio::io_context io;
  ModbusBusOptions options;
  options.endpoint = parse_modbus_endpoint(std::string("rtu:") + name + ":19200:8E1").endpoint;
  options.response_timeout_s = 0.5;
  ModbusBus bus(io, options);
  bus.start();
  int done = 0;
  failures = 0;
  const auto start = std::chrono::steady_clock::now();
  // One request at a time, as a device poll loop issues them.
  std::function<void()> next = [&] {
    bus.read(1, 0, static_cast<std::uint16_t>(registers),
             [&](std::error_code ec, std::vector<std::uint16_t>) {
               if (ec) ++failures;
               if (++done < transactions) next();
             });
  };
  next();
  while (done < transactions) {
    io.run_one_for(std::chrono::milliseconds(100));
    if (io.stopped()) io.restart();
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  bus.stop();
  peer.stop();
  ::close(slave);
  ::close(master);
  return transactions / seconds;
}

}  // namespace

int main() {
  constexpr double kBaud = 19200;
  constexpr double kBitsPerChar = 11;  // start + 8 data + even parity + stop
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  std::printf(
      "Modbus RTU at 19200 8E1 over a pty, read holding registers, one request at a time\n");
  std::printf("registers  frame-limit/s  measured/s  fraction  raw pty/s  failures\n");
  for (int registers : {1, 10, 17}) {
    const double request_chars = 8, reply_chars = 5 + 2.0 * registers;
    const double wire_s = (request_chars + reply_chars + 2 * 3.5) * kBitsPerChar / kBaud;
    const double limit = 1.0 / wire_s;
    int failures = 0, raw_failures = 0;
    const double rate = measure(200, registers, static_cast<int>(wire_s * 1e6), failures);
    const double raw = measure(2000, registers, 0, raw_failures);
    std::printf("%9d  %13.1f  %10.1f  %7.1f%%  %9.0f  %d\n", registers, limit, rate,
                100 * rate / limit, raw, failures + raw_failures);
  }
  return 0;
}
