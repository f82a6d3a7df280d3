#pragma once
// One Modbus line (RTU on a serial port, or TCP) shared by several slave devices. libmodbus is
// blocking, so the bus owns one worker thread that runs every transaction in turn; results are
// posted to the Asio io_context the devices live on (DESIGN.md).
//
//   request (any thread) ─► queue: urgent first, then commands, then background polls;
//        full (max_queued_requests) ─► post handler(kQueueFull)  (urgent ones always go in)
//        ─► worker: connect if needed (urgent: retried through a reconnect)
//        ─► set slave id ─► transaction ─ok────────────────────────► post handler(ok, words)
//                              ├─exception reply ─────────────────► post handler(exception)
//                              ├─timeout/CRC ─► flush ─► retry (bounded, idempotent requests)
//                              │                          └─ exhausted ─► post handler(kTimeout)
//                              └─socket/port error ─► close, link down ─► post handler(kLinkLost)
//   link down ─► next request reconnects (at most once per reconnect interval) ─► link up
//
// Keep-alive polling is the devices' job (dispenser.h, tilt_table.h): each polls its state
// often enough for its communication watchdog.

#include <atomic>
#include <boost/asio/io_context.hpp>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <string_view>
#include <system_error>
#include <thread>
#include <vector>

#include "drivers/device.h"
#include "firmware_protocols/modbus/register_map.h"

namespace flexcast::drivers {

/// Where a Modbus bus is.
struct ModbusEndpoint {
  /// Transport.
  enum class Kind { kRtu, kTcp };
  Kind kind = Kind::kTcp;          ///< RTU (serial) or TCP
  std::string device;              ///< RTU: serial device path
  int baud = 19200;                ///< RTU: bits per second
  char parity = 'E';               ///< RTU: 'N', 'E' or 'O'
  int data_bits = 8;               ///< RTU: 7 or 8
  int stop_bits = 1;               ///< RTU: 1 or 2
  std::string host = "127.0.0.1";  ///< TCP: host name or address
  int port = 502;                  ///< TCP: port
  /// The endpoint in the syntax parse_modbus_endpoint() reads.
  std::string to_string() const;
};

/// Outcome of parse_modbus_endpoint().
struct ModbusEndpointParse {
  ModbusEndpoint endpoint;  ///< valid when error is empty
  std::string error;        ///< what is wrong and what is accepted
};

/// Parses `rtu:PORT[:BAUD[:8E1]]` (default 19200 8E1) or `tcp:HOST:PORT`.
ModbusEndpointParse parse_modbus_endpoint(std::string_view text);

/// The error category of Modbus exception replies (value = modbus::ExceptionCode).
const std::error_category& modbus_exception_category();
/// A Modbus exception reply as an error_code.
std::error_code make_error_code(modbus::ExceptionCode code);
/// A device's refusal of a command as the driver's error: exception 6 (busy) → kBusy, 3 (illegal
/// data value) → kBadArgument, 4 (device failure) → `device_failure`; any other error unchanged.
std::error_code command_refusal(std::error_code ec, DriverError device_failure);

/// Timing and retry policy of a bus.
struct ModbusBusOptions {
  ModbusEndpoint endpoint;            ///< where the bus is
  double response_timeout_s = 0.2;    ///< wait for a reply, s
  int retries = 2;                    ///< extra attempts of a retryable request after a timeout
  double reconnect_interval_s = 0.5;  ///< minimum time between two connection attempts, s
  std::size_t max_queued_requests =
      64;                           ///< queued requests beyond which kQueueFull (urgent exempt)
  int urgent_connect_attempts = 3;  ///< connection attempts for an urgent request
};

/// How one request may be handled.
struct ModbusRequestOptions {
  bool retry = true;        ///< false for non-idempotent writes: one attempt, the caller reads back
  bool urgent = false;      ///< put ahead of every queued request (emergency stop)
  bool background = false;  ///< a keep-alive poll: queued behind every command
};

/// Counters of a bus, for diagnostics and benches.
struct ModbusBusStats {
  std::uint64_t transactions = 0;    ///< requests answered (including exception replies)
  std::uint64_t timeouts = 0;        ///< attempts without a (valid) reply
  std::uint64_t retries = 0;         ///< attempts repeated after a timeout
  std::uint64_t link_losses = 0;     ///< times the link went down
  std::uint64_t reconnects = 0;      ///< successful connections after the first
  std::uint64_t refused_full = 0;    ///< requests refused with kQueueFull
  std::uint64_t refused_in_use = 0;  ///< RTU connections refused: another process holds the line
  std::uint64_t wire_bytes = 0;      ///< RTU: bytes of requests and replies on the line (estimate)
  double busy_s = 0;                 ///< time the worker spent in transactions, s
};

/// A Modbus master with one worker thread.
class ModbusBus {
 public:
  /// Receives the registers read (empty on error).
  using ReadHandler = std::function<void(std::error_code, std::vector<std::uint16_t>)>;
  /// Receives link changes: up or down, with a reason for people.
  using LinkHandler = std::function<void(bool up, const std::string& why)>;

  /// A bus whose handlers run on `io`; nothing is opened before start().
  ModbusBus(boost::asio::io_context& io, const ModbusBusOptions& options);
  /// Stops the worker (pending requests fail with kAborted).
  ~ModbusBus();
  ModbusBus(const ModbusBus&) = delete;
  ModbusBus& operator=(const ModbusBus&) = delete;

  /// Starts the worker thread; the link is opened by the first request.
  void start();
  /// Stops the worker; queued requests complete with kAborted.
  void stop();
  /// Reads `count` holding registers (function 3) of `slave` from `address`.
  void read(int slave, std::uint16_t address, std::uint16_t count, ReadHandler handler,
            ModbusRequestOptions options = {});
  /// Writes holding registers (function 6 for one word, 16 for more) of `slave`.
  void write(int slave, std::uint16_t address, std::vector<std::uint16_t> words,
             CompletionHandler handler, ModbusRequestOptions options = {});
  /// Sets the receiver of link changes (called on the io_context).
  void set_link_handler(LinkHandler handler);
  /// True while the link is believed up.
  bool link_up() const { return link_up_.load(); }
  /// The endpoint.
  const ModbusEndpoint& endpoint() const { return options_.endpoint; }
  /// A copy of the counters.
  ModbusBusStats stats() const;

 private:
  struct Request {
    int slave = 1;
    bool is_write = false;
    std::uint16_t address = 0;
    std::uint16_t count = 0;
    std::vector<std::uint16_t> words;
    ModbusRequestOptions options;
    ReadHandler on_read;
    CompletionHandler on_write;
  };
  void enqueue(Request request);
  void run();
  bool connect();
  void disconnect(const std::string& why);
  void execute(Request& request);
  bool connect_for(const Request& request);
  void complete(Request& request, std::error_code ec, std::vector<std::uint16_t> words);

  boost::asio::io_context& io_;
  ModbusBusOptions options_;
  void* ctx_ = nullptr;  // modbus_t*, used only by the worker
  std::thread worker_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Request> queue_;
  bool stopping_ = false;
  bool running_ = false;
  bool ever_connected_ = false;
  std::chrono::steady_clock::time_point last_connect_attempt_{};
  std::atomic<bool> link_up_{false};
  ModbusBusStats stats_;
  LinkHandler link_handler_;
};

}  // namespace flexcast::drivers
