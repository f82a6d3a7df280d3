#pragma once
// Small helpers shared by the driver tests: running an io_context until a condition holds, and
// the host's own housekeeping commands that a printer's executed log contains besides the job.

#include <boost/asio/io_context.hpp>
#include <chrono>
#include <functional>
#include <string>
#include <system_error>
#include <vector>

namespace flexcast::drivers::testing {

/// Runs `io` in small slices until `done()` or `limit` passes; returns done().
inline bool run_until(boost::asio::io_context& io, const std::function<bool()>& done,
                      std::chrono::milliseconds limit = std::chrono::seconds(5)) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (!done() && std::chrono::steady_clock::now() < deadline) {
    io.run_for(std::chrono::milliseconds(2));
    if (io.stopped()) io.restart();
  }
  return done();
}

/// Starts an operation that takes a completion handler and runs `io` until it completes or
/// `limit` passes; its error, or std::errc::timed_out when it never completed.
inline std::error_code complete(
    boost::asio::io_context& io,
    const std::function<void(std::function<void(std::error_code)>)>& start,
    std::chrono::milliseconds limit) {
  std::error_code result = std::make_error_code(std::errc::timed_out);
  bool done = false;
  start([&](std::error_code ec) {
    result = ec;
    done = true;
  });
  run_until(
      io, [&] { return done; }, limit);
  return result;
}

/// Runs `io` for `duration` (handlers keep firing).
inline void run_for(boost::asio::io_context& io, std::chrono::milliseconds duration) {
  run_until(
      io, [] { return false; }, duration);
}

/// The executed log without what the host sends on its own: line-number resets (M110),
/// auto-report requests (M155) and M105 silence pokes.
inline std::vector<std::string> without_housekeeping(const std::vector<std::string>& executed) {
  std::vector<std::string> job;
  for (const std::string& line : executed) {
    if (line.rfind("M110", 0) == 0 || line.rfind("M155", 0) == 0 || line == "M105") continue;
    job.push_back(line);
  }
  return job;
}

/// Path of a file in tests/drivers/data.
inline std::string driver_test_data(const std::string& name) {
  return std::string(FLEXCAST_SOURCE_DIR) + "/tests/drivers/data/" + name;
}

}  // namespace flexcast::drivers::testing
