#include "drivers/modbus/modbus_bus.h"

#include <modbus/modbus.h>
#include <sys/file.h>

#include <boost/asio/post.hpp>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <iterator>

namespace flexcast::drivers {
namespace {

class ModbusExceptionCategory : public std::error_category {
 public:
  const char* name() const noexcept override { return "modbus.exception"; }
  std::string message(int value) const override {
    switch (static_cast<modbus::ExceptionCode>(value)) {
      case modbus::ExceptionCode::kNone:
        return "no exception";
      case modbus::ExceptionCode::kIllegalFunction:
        return "Modbus exception 1: illegal function";
      case modbus::ExceptionCode::kIllegalDataAddress:
        return "Modbus exception 2: illegal data address";
      case modbus::ExceptionCode::kIllegalDataValue:
        return "Modbus exception 3: illegal data value";
      case modbus::ExceptionCode::kServerDeviceFailure:
        return "Modbus exception 4: the device cannot do it in its current state";
      case modbus::ExceptionCode::kServerDeviceBusy:
        return "Modbus exception 6: device busy";
    }
    return "Modbus exception " + std::to_string(value);
  }
};

template <typename T>
bool parse_number(std::string_view text, T& out) {
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && ptr == text.data() + text.size() && !text.empty();
}

modbus_t* as_ctx(void* ctx) {
  return static_cast<modbus_t*>(ctx);
}

}  // namespace

const std::error_category& modbus_exception_category() {
  static const ModbusExceptionCategory category;
  return category;
}

std::error_code make_error_code(modbus::ExceptionCode code) {
  return {static_cast<int>(code), modbus_exception_category()};
}

std::error_code command_refusal(std::error_code ec, DriverError device_failure) {
  if (ec == make_error_code(modbus::ExceptionCode::kServerDeviceBusy)) return DriverError::kBusy;
  if (ec == make_error_code(modbus::ExceptionCode::kIllegalDataValue)) {
    return DriverError::kBadArgument;
  }
  if (ec == make_error_code(modbus::ExceptionCode::kServerDeviceFailure)) return device_failure;
  return ec;
}

std::string ModbusEndpoint::to_string() const {
  if (kind == Kind::kTcp) return "tcp:" + host + ":" + std::to_string(port);
  return "rtu:" + device + ":" + std::to_string(baud) + ":" + std::to_string(data_bits) + parity +
         std::to_string(stop_bits);
}

ModbusEndpointParse parse_modbus_endpoint(std::string_view text) {
  ModbusEndpointParse result;
  const std::string accepted = " (expected rtu:PORT[:BAUD[:8E1]] or tcp:HOST:PORT)";
  auto error = [&](const std::string& what) {
    result.error = what + accepted;
    return result;
  };
  if (text.rfind("tcp:", 0) == 0) {
    const std::string_view rest = text.substr(4);
    const auto colon = rest.rfind(':');
    if (colon == std::string_view::npos || colon == 0)
      return error("'" + std::string(text) + "' lacks HOST:PORT");
    int port = 0;
    if (!parse_number(rest.substr(colon + 1), port) || port < 1 || port > 65535) {
      return error("bad TCP port in '" + std::string(text) + "'");
    }
    result.endpoint.kind = ModbusEndpoint::Kind::kTcp;
    result.endpoint.host = std::string(rest.substr(0, colon));
    result.endpoint.port = port;
    return result;
  }
  if (text.rfind("rtu:", 0) == 0) {
    std::vector<std::string_view> parts;
    std::string_view rest = text.substr(4);
    while (true) {
      const auto colon = rest.find(':');
      parts.push_back(rest.substr(0, colon));
      if (colon == std::string_view::npos) break;
      rest = rest.substr(colon + 1);
    }
    if (parts.empty() || parts[0].empty() || parts.size() > 3) {
      return error("bad RTU endpoint '" + std::string(text) + "'");
    }
    ModbusEndpoint& e = result.endpoint;
    e.kind = ModbusEndpoint::Kind::kRtu;
    e.device = std::string(parts[0]);
    if (parts.size() >= 2 && (!parse_number(parts[1], e.baud) || e.baud < 300)) {
      return error("bad baud rate '" + std::string(parts[1]) + "'");
    }
    if (parts.size() == 3) {
      const std::string_view f = parts[2];
      if (f.size() != 3 || (f[0] != '7' && f[0] != '8') ||
          (f[1] != 'N' && f[1] != 'E' && f[1] != 'O') || (f[2] != '1' && f[2] != '2')) {
        return error("bad frame format '" + std::string(f) + "', e.g. 8E1 or 8N2");
      }
      e.data_bits = f[0] - '0';
      e.parity = f[1];
      e.stop_bits = f[2] - '0';
    }
    return result;
  }
  return error("unknown Modbus endpoint '" + std::string(text) + "'");
}

ModbusBus::ModbusBus(boost::asio::io_context& io, const ModbusBusOptions& options)
    : io_(io), options_(options) {}

ModbusBus::~ModbusBus() {
  stop();
}

void ModbusBus::start() {
  std::lock_guard lock(mutex_);
  if (running_) return;
  running_ = true;
  stopping_ = false;
  worker_ = std::thread([this] { run(); });
}

void ModbusBus::stop() {
  {
    std::lock_guard lock(mutex_);
    if (!running_) return;
    stopping_ = true;
  }
  wake_.notify_all();
  worker_.join();
  std::deque<Request> left;
  {
    std::lock_guard lock(mutex_);
    left.swap(queue_);
    running_ = false;
  }
  for (Request& request : left) complete(request, make_error_code(DriverError::kAborted), {});
}

void ModbusBus::set_link_handler(LinkHandler handler) {
  std::lock_guard lock(mutex_);
  link_handler_ = std::move(handler);
}

ModbusBusStats ModbusBus::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

void ModbusBus::read(int slave, std::uint16_t address, std::uint16_t count, ReadHandler handler,
                     ModbusRequestOptions options) {
  Request request;
  request.slave = slave;
  request.address = address;
  request.count = count;
  request.options = options;
  request.on_read = std::move(handler);
  enqueue(std::move(request));
}

void ModbusBus::write(int slave, std::uint16_t address, std::vector<std::uint16_t> words,
                      CompletionHandler handler, ModbusRequestOptions options) {
  Request request;
  request.slave = slave;
  request.is_write = true;
  request.address = address;
  request.count = static_cast<std::uint16_t>(words.size());
  request.words = std::move(words);
  request.options = options;
  request.on_write = std::move(handler);
  enqueue(std::move(request));
}

void ModbusBus::enqueue(Request request) {
  {
    std::lock_guard lock(mutex_);
    if (!running_ || stopping_) {
      complete(request, make_error_code(DriverError::kNotConnected), {});
      return;
    }
    if (request.options.urgent) {
      queue_.push_front(std::move(request));
    } else if (queue_.size() >= options_.max_queued_requests) {
      ++stats_.refused_full;
      complete(request, make_error_code(DriverError::kQueueFull), {});
      return;
    } else if (request.options.background) {
      queue_.push_back(std::move(request));
    } else {
      // Commands go ahead of queued polls, so a busy line never starves them.
      auto at = queue_.end();
      while (at != queue_.begin() && std::prev(at)->options.background) --at;
      queue_.insert(at, std::move(request));
    }
  }
  wake_.notify_one();
}

void ModbusBus::complete(Request& request, std::error_code ec, std::vector<std::uint16_t> words) {
  if (request.is_write) {
    if (request.on_write) boost::asio::post(io_, [h = std::move(request.on_write), ec] { h(ec); });
  } else if (request.on_read) {
    boost::asio::post(io_, [h = std::move(request.on_read), ec, w = std::move(words)]() mutable {
      h(ec, std::move(w));
    });
  }
}

void ModbusBus::run() {
  while (true) {
    Request request;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (stopping_) break;
      request = std::move(queue_.front());
      queue_.pop_front();
    }
    execute(request);
  }
  if (ctx_) {
    modbus_close(as_ctx(ctx_));
    modbus_free(as_ctx(ctx_));
    ctx_ = nullptr;
  }
  link_up_ = false;
}

bool ModbusBus::connect() {
  if (link_up_) return true;
  const auto now = std::chrono::steady_clock::now();
  const auto interval = std::chrono::duration<double>(options_.reconnect_interval_s);
  if (last_connect_attempt_.time_since_epoch().count() != 0 &&
      now - last_connect_attempt_ < interval) {
    return false;
  }
  last_connect_attempt_ = now;
  if (!ctx_) {
    const ModbusEndpoint& e = options_.endpoint;
    ctx_ = e.kind == ModbusEndpoint::Kind::kTcp
               ? modbus_new_tcp_pi(e.host.c_str(), std::to_string(e.port).c_str())
               : modbus_new_rtu(e.device.c_str(), e.baud, e.parity, e.data_bits, e.stop_bits);
    if (!ctx_) return false;
    const double t = std::max(0.001, options_.response_timeout_s);
    const auto seconds = static_cast<std::uint32_t>(t);
    const auto micros = static_cast<std::uint32_t>(std::lround((t - seconds) * 1e6));
    modbus_set_response_timeout(as_ctx(ctx_), seconds, micros);
  }
  if (modbus_connect(as_ctx(ctx_)) != 0) {
    modbus_close(as_ctx(ctx_));
    return false;
  }
  // An RTU line is one process's: a second master on it would garble every frame.
  if (options_.endpoint.kind == ModbusEndpoint::Kind::kRtu &&
      ::flock(modbus_get_socket(as_ctx(ctx_)), LOCK_EX | LOCK_NB) != 0) {
    modbus_close(as_ctx(ctx_));
    std::lock_guard lock(mutex_);
    ++stats_.refused_in_use;
    return false;
  }
  link_up_ = true;
  LinkHandler handler;
  {
    std::lock_guard lock(mutex_);
    if (ever_connected_) ++stats_.reconnects;
    ever_connected_ = true;
    handler = link_handler_;
  }
  if (handler) boost::asio::post(io_, [handler] { handler(true, "connected"); });
  return true;
}

void ModbusBus::disconnect(const std::string& why) {
  if (ctx_) modbus_close(as_ctx(ctx_));
  if (!link_up_.exchange(false)) return;
  LinkHandler handler;
  {
    std::lock_guard lock(mutex_);
    ++stats_.link_losses;
    handler = link_handler_;
  }
  if (handler) boost::asio::post(io_, [handler, why] { handler(false, why); });
}

// RTU frame sizes (address, function, payload, CRC) of a request and its normal reply.
static std::size_t rtu_request_bytes(bool is_write, std::uint16_t count) {
  if (!is_write) return 8;
  return count == 1 ? 8 : 9 + 2 * static_cast<std::size_t>(count);
}
static std::size_t rtu_reply_bytes(bool is_write, std::uint16_t count) {
  return is_write ? 8 : 5 + 2 * static_cast<std::size_t>(count);
}

// An urgent request (a stop) does not wait for the reconnect interval: it tries at once, a few
// times.
bool ModbusBus::connect_for(const Request& request) {
  if (connect()) return true;
  if (!request.options.urgent) return false;
  for (int attempt = 1; attempt < options_.urgent_connect_attempts; ++attempt) {
    last_connect_attempt_ = {};
    if (connect()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

void ModbusBus::execute(Request& request) {
  if (!connect_for(request)) {
    complete(request, make_error_code(DriverError::kNotConnected), {});
    return;
  }
  const auto started = std::chrono::steady_clock::now();
  struct BusyTime {
    ModbusBus& bus;
    std::chrono::steady_clock::time_point started;
    ~BusyTime() {
      std::lock_guard lock(bus.mutex_);
      bus.stats_.busy_s +=
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    }
  } busy_time{*this, started};
  modbus_t* ctx = as_ctx(ctx_);
  modbus_set_slave(ctx, request.slave);
  const int attempts = 1 + (request.options.retry ? std::max(0, options_.retries) : 0);
  std::vector<std::uint16_t> words(request.is_write ? 0 : request.count);
  for (int attempt = 0; attempt < attempts; ++attempt) {
    if (attempt > 0) {
      std::lock_guard lock(mutex_);
      ++stats_.retries;
    }
    int rc = 0;
    if (!request.is_write) {
      rc = modbus_read_registers(ctx, request.address, request.count, words.data());
    } else if (request.words.size() == 1) {
      rc = modbus_write_register(ctx, request.address, request.words[0]);
    } else {
      rc = modbus_write_registers(ctx, request.address, static_cast<int>(request.words.size()),
                                  request.words.data());
    }
    const int err = errno;
    {
      std::lock_guard lock(mutex_);
      stats_.wire_bytes += rtu_request_bytes(request.is_write, request.count) +
                           (rc >= 0 ? rtu_reply_bytes(request.is_write, request.count) : 0);
    }
    if (rc >= 0) {
      {
        std::lock_guard lock(mutex_);
        ++stats_.transactions;
      }
      complete(request, {}, std::move(words));
      return;
    }
    if (err > MODBUS_ENOBASE && err <= EMBXGTAR) {
      {
        std::lock_guard lock(mutex_);
        ++stats_.transactions;
      }
      complete(request, make_error_code(static_cast<modbus::ExceptionCode>(err - MODBUS_ENOBASE)),
               {});
      return;
    }
    if (err == ETIMEDOUT || err == EMBBADCRC || err == EMBBADDATA || err == EMBBADSLAVE ||
        err == EMBBADEXC || err == EMBMDATA) {
      {
        std::lock_guard lock(mutex_);
        ++stats_.timeouts;
      }
      modbus_flush(ctx);
      continue;
    }
    // The socket or port itself failed (peer gone, unplugged): the link is down. A stop is
    // tried again through a reconnect.
    disconnect(std::string("link lost: ") + modbus_strerror(err));
    if (request.options.urgent && attempt + 1 < attempts && connect_for(request)) {
      ctx = as_ctx(ctx_);
      modbus_set_slave(ctx, request.slave);
      continue;
    }
    complete(request, make_error_code(DriverError::kLinkLost), {});
    return;
  }
  complete(request, make_error_code(DriverError::kTimeout), {});
}

}  // namespace flexcast::drivers
