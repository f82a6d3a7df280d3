// Codec throughput: a host frames and parses thousands of lines a second; these must cost
// microseconds at most.
#include <benchmark/benchmark.h>

#include "firmware_protocols/marlin/line_framing.h"
#include "firmware_protocols/marlin/response_parser.h"
#include "firmware_protocols/marlin/send_window.h"

namespace {

using namespace flexcast::marlin;

void BM_FrameLine(benchmark::State& state) {
  long n = 0;
  for (auto _ : state) benchmark::DoNotOptimize(frame_line(++n, "G1 X123.456 Y78.9 E0.0321 F1800"));
}
BENCHMARK(BM_FrameLine);

void BM_CheckReceivedLine(benchmark::State& state) {
  const std::string line = frame_line(1234, "G1 X123.456 Y78.9 E0.0321 F1800");
  for (auto _ : state) {
    benchmark::DoNotOptimize(check_received_line(parse_received_line(line), 1233));
  }
}
BENCHMARK(BM_CheckReceivedLine);

void BM_ParseReplies(benchmark::State& state) {
  const char* lines[] = {"ok", "ok T:200.00 /200.00 B:60.00 /60.00 @:40 B@:20", "Resend: 42",
                         "echo:busy: processing", "Error:checksum mismatch, Last Line: 41"};
  for (auto _ : state) {
    for (const char* line : lines) benchmark::DoNotOptimize(parse_response(line));
  }
  state.SetItemsProcessed(state.iterations() * 5);
}
BENCHMARK(BM_ParseReplies);

void BM_SendWindowPingPong(benchmark::State& state) {
  SendWindow window;
  for (auto _ : state) {
    benchmark::DoNotOptimize(window.push("G1 X1 Y2"));
    window.on_ok();
  }
}
BENCHMARK(BM_SendWindowPingPong);

}  // namespace
