#include "sim/modbus/modbus_tcp_server.h"

#include <vector>

namespace flexcast::sim {
namespace {
constexpr int kMappedRegisters = 256;  // every table lives below this address
}

void serve_request(modbus_t* ctx, modbus_mapping_t* mapping, const std::uint8_t* request,
                   int length, ModbusDevice& device, const SimTime& now) {
  const int h = modbus_get_header_length(ctx);
  if (length < h + 1) return;
  const std::uint8_t function = request[h];
  auto word = [&](int offset) {
    return static_cast<std::uint16_t>(request[h + offset] << 8 | request[h + offset + 1]);
  };
  using modbus::ExceptionCode;
  ExceptionCode code = ExceptionCode::kNone;
  switch (function) {
    case MODBUS_FC_READ_HOLDING_REGISTERS: {
      if (length < h + 5) return;
      const std::uint16_t address = word(1), count = word(3);
      if (count < 1 || count > MODBUS_MAX_READ_REGISTERS) {
        code = ExceptionCode::kIllegalDataValue;
      } else if (address + count > kMappedRegisters) {
        code = ExceptionCode::kIllegalDataAddress;
      } else {
        code = device.read_registers(address, count, mapping->tab_registers + address, now);
      }
      break;
    }
    case MODBUS_FC_WRITE_SINGLE_REGISTER: {
      if (length < h + 5) return;
      const std::uint16_t value = word(3);
      code = device.write_registers(word(1), std::span<const std::uint16_t>(&value, 1), now);
      break;
    }
    case MODBUS_FC_WRITE_MULTIPLE_REGISTERS: {
      if (length < h + 6) return;
      const std::uint16_t address = word(1), count = word(3);
      const int bytes = request[h + 5];
      if (count < 1 || count > MODBUS_MAX_WRITE_REGISTERS || bytes != 2 * count ||
          length < h + 6 + bytes) {
        code = ExceptionCode::kIllegalDataValue;
      } else {
        std::vector<std::uint16_t> values(count);
        for (int i = 0; i < count; ++i) values[i] = word(6 + 2 * i);
        code = device.write_registers(address, values, now);
      }
      break;
    }
    default:
      device.advance(now);
      code = ExceptionCode::kIllegalFunction;
      break;
  }
  if (device.drop_response()) return;  // executed, but the reply is lost
  if (code != ExceptionCode::kNone) {
    modbus_reply_exception(ctx, request, static_cast<unsigned>(code));
  } else {
    modbus_reply(ctx, request, length, mapping);
  }
}

ModbusTcpServer::ModbusTcpServer(boost::asio::io_context& io, const SimClock& clock,
                                 ModbusDevice& device)
    : clock_(clock), device_(device), acceptor_(io), tick_timer_(io) {}

ModbusTcpServer::~ModbusTcpServer() {
  if (mapping_) modbus_mapping_free(mapping_);
  if (ctx_) modbus_free(ctx_);
}

std::error_code ModbusTcpServer::open(const std::string& host, std::uint16_t port) {
  ctx_ = modbus_new_tcp(host.c_str(), port);
  mapping_ = modbus_mapping_new(0, 0, kMappedRegisters, 0);
  if (!ctx_ || !mapping_) return std::make_error_code(std::errc::not_enough_memory);
  modbus_set_byte_timeout(ctx_, 0,
                          100000);  // a client stalling mid-frame holds the bus 0.1 s at most
  boost::system::error_code ec;
  const boost::asio::ip::tcp::endpoint endpoint(boost::asio::ip::make_address(host, ec), port);
  if (ec) return std::make_error_code(std::errc::invalid_argument);
  acceptor_.open(endpoint.protocol(), ec);
  if (!ec) acceptor_.set_option(boost::asio::ip::tcp::acceptor::reuse_address(true), ec);
  if (!ec) acceptor_.bind(endpoint, ec);
  if (!ec) acceptor_.listen(boost::asio::socket_base::max_listen_connections, ec);
  if (ec) return std::error_code(ec.value(), std::system_category());
  port_ = acceptor_.local_endpoint().port();
  return {};
}

void ModbusTcpServer::start() {
  accept();
  tick();
}

void ModbusTcpServer::tick() {
  device_.advance(clock_.now());
  tick_timer_.expires_after(std::chrono::milliseconds(20));
  tick_timer_.async_wait([this](const boost::system::error_code& ec) {
    if (!ec) tick();
  });
}

void ModbusTcpServer::accept() {
  acceptor_.async_accept(
      [this](const boost::system::error_code& ec, boost::asio::ip::tcp::socket socket) {
        if (ec == boost::asio::error::operation_aborted) return;
        if (!ec) {
          boost::system::error_code ignored;
          socket.set_option(boost::asio::ip::tcp::no_delay(true), ignored);
          wait(std::make_shared<boost::asio::ip::tcp::socket>(std::move(socket)));
        }
        accept();
      });
}

void ModbusTcpServer::wait(std::shared_ptr<boost::asio::ip::tcp::socket> socket) {
  socket->async_wait(boost::asio::ip::tcp::socket::wait_read,
                     [this, socket](const boost::system::error_code& ec) {
                       if (ec) return;
                       std::uint8_t request[MODBUS_TCP_MAX_ADU_LENGTH];
                       modbus_set_socket(ctx_, socket->native_handle());
                       const int length = modbus_receive(ctx_, request);
                       if (length < 0) {  // closed by the peer or not Modbus: drop the connection
                         boost::system::error_code ignored;
                         socket->close(ignored);
                         return;
                       }
                       if (length > 0)
                         serve_request(ctx_, mapping_, request, length, device_, clock_.now());
                       wait(socket);
                     });
}

}  // namespace flexcast::sim
