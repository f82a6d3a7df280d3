// The Marlin host against scripted peers on a real pty pair (openpty): a port where nothing
// answers, a printer that goes silent after synchronising, bad options.
#include "drivers/printer/marlin_host.h"

#include <gtest/gtest.h>
#include <pty.h>
#include <unistd.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/posix/stream_descriptor.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/write.hpp>

#include "firmware_protocols/marlin/line_framing.h"
#include "tests/drivers/helpers/hil.h"

namespace flexcast::drivers {
namespace {

using namespace std::chrono_literals;
using testing::run_until;

// The far end of a pty, answering each received line through `script` (empty = stay silent).
class ScriptedPeer {
 public:
  explicit ScriptedPeer(boost::asio::io_context& io) : master_(io) {
    int master = -1, slave = -1;
    char name[256] = {};
    EXPECT_EQ(openpty(&master, &slave, name, nullptr, nullptr), 0);
    slave_ = slave;  // held open (as cellsim does) so the master never reads EIO between hosts
    path_ = name;
    master_.assign(master);
    read();
  }
  ~ScriptedPeer() { ::close(slave_); }
  const std::string& path() const { return path_; }
  void write(const std::string& text) { boost::asio::write(master_, boost::asio::buffer(text)); }
  std::function<std::string(const std::string&)> script;
  std::vector<std::string> received;

 private:
  void read() {
    master_.async_read_some(boost::asio::buffer(buffer_),
                            [this](boost::system::error_code ec, std::size_t n) {
                              if (ec) return;
                              pending_.append(buffer_.data(), n);
                              std::size_t eol;
                              while ((eol = pending_.find('\n')) != std::string::npos) {
                                std::string line = pending_.substr(0, eol);
                                pending_.erase(0, eol + 1);
                                received.push_back(line);
                                if (script) {
                                  const std::string reply = script(line);
                                  if (!reply.empty())
                                    boost::asio::write(master_, boost::asio::buffer(reply));
                                }
                              }
                              read();
                            });
  }
  boost::asio::posix::stream_descriptor master_;
  std::array<char, 512> buffer_{};
  std::string pending_;
  std::string path_;
  int slave_ = -1;
};

MarlinHostOptions fast_options(const std::string& port) {
  MarlinHostOptions options;
  options.serial.port = port;
  options.start_wait_s = 0.05;
  options.sync_timeout_s = 0.1;
  options.sync_attempts = 2;
  options.response_timeout_s = 0.1;
  options.max_pokes = 2;
  options.temperature_interval_s = 0;
  return options;
}

TEST(DriversMarlinHost, DeadPortFailsActivationWithTimeoutAndAClearMessage) {
  boost::asio::io_context io;
  ScriptedPeer peer(io);  // never answers
  MarlinHost host(io, fast_options(peer.path()));
  std::error_code result = make_error_code(DriverError::kBusy);
  host.activate([&](std::error_code ec) { result = ec; });
  ASSERT_TRUE(run_until(
      io, [&] { return result != make_error_code(DriverError::kBusy); }, 3s));
  EXPECT_EQ(result, make_error_code(DriverError::kTimeout));
  EXPECT_NE(host.read().last_error.find("no answer from the printer"), std::string::npos);
  EXPECT_EQ(host.read().state, PrinterState::kInactive);
  // Two M110 attempts, each a correctly framed line 0.
  ASSERT_EQ(peer.received.size(), 2u);
  EXPECT_EQ(peer.received[0], marlin::frame_line(0, "M110 N0"));
}

TEST(DriversMarlinHost, SilentPrinterIsPokedWithM105BeforeTheLinkIsDeclaredLost) {
  boost::asio::io_context io;
  ScriptedPeer peer(io);
  bool synced = false;
  peer.script = [&](const std::string& line) -> std::string {
    if (!synced && line.find("M110") != std::string::npos) {
      synced = true;
      return "ok\n";
    }
    return "";  // then silent
  };
  MarlinHost host(io, fast_options(peer.path()));
  std::vector<EventKind> events;
  host.set_event_handler([&](const DeviceEvent& e) { events.push_back(e.kind); });
  std::error_code activated = make_error_code(DriverError::kBusy);
  host.activate([&](std::error_code ec) { activated = ec; });
  ASSERT_TRUE(run_until(
      io, [&] { return activated != make_error_code(DriverError::kBusy); }, 2s));
  ASSERT_FALSE(activated);
  std::error_code reply_ec;
  bool replied = false;
  host.send("G28", [&](std::error_code ec, const std::vector<std::string>&) {
    reply_ec = ec;
    replied = true;
  });
  ASSERT_TRUE(run_until(
      io, [&] { return replied; }, 3s));
  EXPECT_EQ(reply_ec, make_error_code(DriverError::kTimeout));
  EXPECT_EQ(host.read().state, PrinterState::kLinkLost);
  EXPECT_EQ(std::count(peer.received.begin(), peer.received.end(), "M105"), 2);
  EXPECT_EQ(std::count(events.begin(), events.end(), EventKind::kTimeoutPoke), 2);
  EXPECT_EQ(events.back(), EventKind::kLinkLost);
}

TEST(DriversMarlinHost, BusyKeepAlivesExtendTheTimeout) {
  boost::asio::io_context io;
  ScriptedPeer peer(io);
  peer.script = [&](const std::string& line) -> std::string {
    if (line.find("M110") != std::string::npos) return "ok\n";
    return "";
  };
  MarlinHost host(io, fast_options(peer.path()));
  std::error_code activated = make_error_code(DriverError::kBusy);
  host.activate([&](std::error_code ec) { activated = ec; });
  ASSERT_TRUE(run_until(
      io, [&] { return activated != make_error_code(DriverError::kBusy); }, 2s));
  bool replied = false;
  std::error_code reply_ec;
  host.send("G28", [&](std::error_code ec, const std::vector<std::string>&) {
    replied = true;
    reply_ec = ec;
  });
  // A long homing: `busy:` every 50 ms for 0.6 s (6 timeouts long), then its ok.
  boost::asio::steady_timer timer(io);
  int beats = 0;
  std::function<void()> beat = [&] {
    timer.expires_after(50ms);
    timer.async_wait([&](boost::system::error_code) {
      peer.write(++beats < 12 ? "echo:busy: processing\n" : "ok\n");
      if (beats < 12) beat();
    });
  };
  beat();
  ASSERT_TRUE(run_until(
      io, [&] { return replied; }, 3s));
  EXPECT_FALSE(reply_ec) << reply_ec.message();
  EXPECT_EQ(std::count(peer.received.begin(), peer.received.end(), "M105"), 0);
  EXPECT_EQ(host.read().link.busy_seen, 11u);
  EXPECT_EQ(host.read().state, PrinterState::kIdle);
}

TEST(DriversMarlinHost, RejectsOptionsThatCannotWork) {
  boost::asio::io_context io;
  MarlinHostOptions options;
  EXPECT_EQ(MarlinHost(io, options).configure(), ReturnType::kBadArgument);
  options.serial.port = "/dev/null";
  options.window_lines = 9;
  MarlinHost wide(io, options);
  EXPECT_EQ(wide.configure(), ReturnType::kBadArgument);
  EXPECT_NE(wide.read().last_error.find("window_lines"), std::string::npos);
  options.window_lines = 1;
  MarlinHost host(io, options);
  EXPECT_EQ(host.configure(), ReturnType::kOk);
  EXPECT_EQ(host.stream(make_gcode_job({"G28"}), nullptr), ReturnType::kInvalidState);
  EXPECT_EQ(host.send("M105", nullptr), ReturnType::kInvalidState);
}

TEST(DriversMarlinHost, WrongPortFailsActivationWithOpenFailed) {
  boost::asio::io_context io;
  MarlinHost host(io, fast_options("/dev/ttyUSB-not-there"));
  std::error_code result = make_error_code(DriverError::kBusy);
  host.activate([&](std::error_code ec) { result = ec; });
  run_until(
      io, [&] { return result != make_error_code(DriverError::kBusy); }, 1s);
  EXPECT_EQ(result, make_error_code(DriverError::kOpenFailed));
  EXPECT_NE(host.read().last_error.find("does not exist"), std::string::npos);
}

}  // namespace
}  // namespace flexcast::drivers
