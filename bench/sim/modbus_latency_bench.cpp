// Modbus TCP latency of the simulated dispenser: a libmodbus client reads 10 registers from a
// server running its own Asio thread, as cellsim does. Target: median under 1 ms.
//   bench_sim_modbus [--benchmark_repetitions=N]
#include <benchmark/benchmark.h>
#include <modbus.h>

#include <algorithm>
#include <chrono>
#include <thread>
#include <vector>

#include "sim/modbus/modbus_tcp_server.h"
#include "sim/modbus/resin_dispenser.h"

namespace {

using namespace flexcast::sim;

void BM_ReadTenRegistersOverTcp(benchmark::State& state) {
  const SimClock clock(1);
  boost::asio::io_context io;
  ResinDispenser dispenser;
  ModbusTcpServer server(io, clock, dispenser);
  if (server.open("127.0.0.1", 0)) {
    state.SkipWithError("cannot listen");
    return;
  }
  server.start();
  std::thread thread([&io] { io.run(); });
  modbus_t* client = modbus_new_tcp("127.0.0.1", server.port());
  modbus_set_slave(client, 1);
  if (modbus_connect(client) != 0) {
    state.SkipWithError("cannot connect");
  } else {
    std::vector<double> latencies_us;
    std::uint16_t registers[10];
    for (auto _ : state) {
      const auto start = std::chrono::steady_clock::now();
      if (modbus_read_registers(client, 0, 10, registers) != 10) {
        state.SkipWithError("read failed");
        break;
      }
      latencies_us.push_back(
          std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start)
              .count());
    }
    if (!latencies_us.empty()) {
      std::sort(latencies_us.begin(), latencies_us.end());
      state.counters["median_us"] = latencies_us[latencies_us.size() / 2];
      state.counters["p99_us"] = latencies_us[latencies_us.size() * 99 / 100];
    }
  }
  modbus_close(client);
  modbus_free(client);
  io.stop();
  thread.join();
}
BENCHMARK(BM_ReadTenRegistersOverTcp)->UseRealTime()->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
