#include "drivers/serial/serial_link.h"

#include <fcntl.h>
#include <libserialport.h>
#include <sys/file.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <termios.h>
#include <unistd.h>

#include <boost/asio/post.hpp>
#include <boost/asio/read.hpp>
#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "drivers/serial/custom_baud.h"
#include "drivers/serial/serial_ports.h"

namespace flexcast::drivers {
namespace {

// A real port has a device behind it in sysfs; ptys (/dev/pts/N, /dev/ptmx) do not.
bool is_real_port(const std::string& path) {
  std::error_code ec;
  const std::filesystem::path resolved = std::filesystem::canonical(path, ec);
  if (ec) return false;
  const std::string name = resolved.filename().string();
  if (resolved.parent_path() == "/dev/pts") return false;
  return std::filesystem::exists("/sys/class/tty/" + name + "/device", ec);
}

speed_t standard_speed(int baud) {
  switch (baud) {
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    case 460800:
      return B460800;
    case 500000:
      return B500000;
    case 921600:
      return B921600;
    case 1000000:
      return B1000000;
    default:
      return 0;
  }
}

std::string sp_error_text() {
  char* message = sp_last_error_message();
  std::string text = message ? message : "unknown libserialport error";
  sp_free_error_message(message);
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  return text;
}

// The pid holding an flock on the file `fd` refers to, from /proc/locks; 0 when not known.
long flock_holder(int fd) {
  struct stat st {};
  if (fstat(fd, &st) != 0) return 0;
  std::ifstream locks("/proc/locks");
  std::string line;
  while (std::getline(locks, line)) {
    std::istringstream fields(line);
    std::string index, kind, mode, access, where;
    long pid = 0;
    if (!(fields >> index >> kind >> mode >> access >> pid >> where) || kind != "FLOCK") continue;
    unsigned major_id = 0, minor_id = 0;
    unsigned long inode = 0;
    if (std::sscanf(where.c_str(), "%x:%x:%lu", &major_id, &minor_id, &inode) != 3) continue;
    if (inode == st.st_ino && major_id == major(st.st_dev) && minor_id == minor(st.st_dev))
      return pid;
  }
  return 0;
}

}  // namespace

// One FlexCast process per port: an advisory lock every FlexCast process takes (it also holds
// for root, whom TIOCEXCL does not stop) and TIOCEXCL against other programs' opens.
std::error_code SerialLink::lock_exclusive(int fd, const std::string& path) {
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const long pid = flock_holder(fd);
    error_text_ = "serial port " + path + " is in use by " +
                  (pid > 0 ? "process " + std::to_string(pid) : std::string("another process")) +
                  " (one FlexCast process per port: stop the other one first)";
    holder_pid_ = pid;
    return make_error_code(DriverError::kPortInUse);
  }
  ::ioctl(fd, TIOCEXCL);
  return {};
}

SerialLink::SerialLink(boost::asio::io_context& io) : io_(io), descriptor_(io) {}

SerialLink::~SerialLink() {
  *alive_ = false;
  close();
}

std::error_code SerialLink::fail(std::string text) {
  error_text_ = std::move(text);
  return make_error_code(DriverError::kOpenFailed);
}

std::error_code SerialLink::open(const SerialLinkOptions& options) {
  close();
  error_text_.clear();
  holder_pid_ = 0;
  if (options.baud <= 0)
    return fail("baud rate must be positive, got " + std::to_string(options.baud));
  const ResolvedPort resolved = options.port.rfind("usb:", 0) == 0
                                    ? resolve_serial_port(options.port, list_serial_ports())
                                    : resolve_serial_port(options.port, {});
  if (!resolved.error.empty()) return fail(resolved.error);
  if (!std::filesystem::exists(resolved.path)) {
    return fail("serial port " + resolved.path + " does not exist (see `cellio ports`)");
  }
  const std::error_code ec = is_real_port(resolved.path)
                                 ? open_libserialport(resolved.path, options.baud)
                                 : open_termios(resolved.path, options.baud);
  if (!ec) path_ = resolved.path;
  return ec;
}

std::error_code SerialLink::open_termios(const std::string& path, int baud) {
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0 && errno == EBUSY) {
    error_text_ = "serial port " + path + " is in use (opened exclusively by another program)";
    return make_error_code(DriverError::kPortInUse);
  }
  if (fd < 0) return fail("cannot open " + path + ": " + std::strerror(errno));
  if (const std::error_code ec = lock_exclusive(fd, path)) {
    ::close(fd);
    return ec;
  }
  termios settings{};
  if (tcgetattr(fd, &settings) != 0) {
    const int err = errno;
    ::close(fd);
    return fail(path + " is not a terminal: " + std::strerror(err));
  }
  cfmakeraw(&settings);
  settings.c_cflag &= ~(CSIZE | PARENB | CSTOPB | CRTSCTS);
  settings.c_cflag |= CS8 | CLOCAL | CREAD;
  settings.c_iflag &= ~(IXON | IXOFF | IXANY);
  settings.c_cc[VMIN] = 1;
  settings.c_cc[VTIME] = 0;
  const speed_t speed = standard_speed(baud);
  if (speed != 0) {
    cfsetispeed(&settings, speed);
    cfsetospeed(&settings, speed);
  }
  if (tcsetattr(fd, TCSANOW, &settings) != 0) {
    const int err = errno;
    ::close(fd);
    return fail("cannot configure " + path + ": " + std::strerror(err));
  }
  if (speed == 0) {
    if (const int err = detail::set_custom_baud(fd, baud); err != 0) {
      ::close(fd);
      return fail("cannot set " + std::to_string(baud) + " baud on " + path + ": " +
                  std::strerror(err));
    }
  }
  tcflush(fd, TCIOFLUSH);
  boost::system::error_code assign_error;
  descriptor_.assign(fd, assign_error);
  if (assign_error) {
    ::close(fd);
    return fail("cannot use " + path + ": " + assign_error.message());
  }
  backend_ = SerialBackend::kTermios;
  unplugged_ = false;
  return {};
}

std::error_code SerialLink::open_libserialport(const std::string& path, int baud) {
  sp_port* port = nullptr;
  if (sp_get_port_by_name(path.c_str(), &port) != SP_OK) {
    return fail("libserialport does not know " + path + ": " + sp_error_text());
  }
  auto give_up = [&](const std::string& what) {
    const std::string text = what + " " + path + ": " + sp_error_text();
    sp_close(port);
    sp_free_port(port);
    return fail(text);
  };
  if (sp_open(port, SP_MODE_READ_WRITE) != SP_OK) {
    const std::string text = "cannot open " + path + ": " + sp_error_text();
    sp_free_port(port);
    if (errno == EBUSY) {
      error_text_ = "serial port " + path + " is in use (opened exclusively by another program)";
      return make_error_code(DriverError::kPortInUse);
    }
    return fail(text);
  }
  int locked_fd = -1;
  if (sp_get_port_handle(port, &locked_fd) == SP_OK && locked_fd >= 0) {
    if (const std::error_code ec = lock_exclusive(locked_fd, path)) {
      sp_close(port);
      sp_free_port(port);
      return ec;
    }
  }
  if (sp_set_baudrate(port, baud) != SP_OK)
    return give_up("cannot set " + std::to_string(baud) + " baud on");
  if (sp_set_bits(port, 8) != SP_OK || sp_set_parity(port, SP_PARITY_NONE) != SP_OK ||
      sp_set_stopbits(port, 1) != SP_OK || sp_set_flowcontrol(port, SP_FLOWCONTROL_NONE) != SP_OK) {
    return give_up("cannot set 8N1 without flow control on");
  }
  sp_flush(port, SP_BUF_BOTH);
  int fd = -1;
  if (sp_get_port_handle(port, &fd) != SP_OK || fd < 0) return give_up("no descriptor for");
  // Asio owns a duplicate; libserialport keeps (and finally closes) its own descriptor.
  const int own = fcntl(fd, F_DUPFD_CLOEXEC, 0);
  if (own < 0) return give_up("cannot duplicate the descriptor of");
  boost::system::error_code assign_error;
  descriptor_.assign(own, assign_error);
  if (assign_error) {
    ::close(own);
    return give_up("cannot use");
  }
  sp_port_ = port;
  backend_ = SerialBackend::kLibserialport;
  unplugged_ = false;
  return {};
}

void SerialLink::start_reading(ReadHandler handler) {
  read_handler_ = std::move(handler);
  if (descriptor_.is_open()) read_more();
}

void SerialLink::read_more() {
  std::weak_ptr<bool> alive = alive_;
  const std::uint64_t generation = generation_;
  descriptor_.async_read_some(
      boost::asio::buffer(read_buffer_),
      [this, alive, generation](boost::system::error_code ec, std::size_t n) {
        if (alive.expired() || !*alive.lock() || generation != generation_) return;
        if (ec == boost::asio::error::operation_aborted || !descriptor_.is_open()) return;
        if (ec) {
          report_unplugged(ec);
          return;
        }
        if (read_handler_) read_handler_({}, std::string_view(read_buffer_.data(), n));
        if (descriptor_.is_open() && !unplugged_) read_more();
      });
}

void SerialLink::report_unplugged(std::error_code) {
  if (unplugged_) return;
  unplugged_ = true;
  // Stop every pending operation; the descriptor is dead (EOF or EIO) and must not be polled.
  boost::system::error_code ignored;
  descriptor_.cancel(ignored);
  fail_writes(DriverError::kLinkLost);
  if (read_handler_) read_handler_(make_error_code(DriverError::kLinkLost), {});
}

void SerialLink::write(std::string bytes) {
  if (bytes.empty()) return;
  writes_.push_back({std::move(bytes), {}});
  if (!writing_) write_next();
}

void SerialLink::write_urgent(std::string bytes, CompletionHandler done) {
  if (!is_open()) {
    if (done) boost::asio::post(io_, [done] { done(DriverError::kNotConnected); });
    return;
  }
  // The write in progress (front) cannot be interrupted; go right behind it.
  auto at = writing_ && !writes_.empty() ? writes_.begin() + 1 : writes_.begin();
  writes_.insert(at, {std::move(bytes), std::move(done)});
  if (!writing_) write_next();
}

std::size_t SerialLink::queued_bytes() const {
  std::size_t total = 0;
  for (const PendingWrite& pending : writes_) total += pending.bytes.size() - pending.written;
  return total;
}

// One write_some at a time (not a composed async_write): each step checks the generation, so a
// write of a closed link never continues on the descriptor of the next open().
void SerialLink::write_next() {
  if (writes_.empty() || !is_open()) {
    writing_ = false;
    return;
  }
  writing_ = true;
  std::weak_ptr<bool> alive = alive_;
  const std::uint64_t generation = generation_;
  const PendingWrite& front = writes_.front();
  descriptor_.async_write_some(
      boost::asio::buffer(front.bytes.data() + front.written, front.bytes.size() - front.written),
      [this, alive, generation](boost::system::error_code ec, std::size_t n) {
        if (alive.expired() || !*alive.lock()) return;
        if (generation != generation_) return;  // closed since: its done has run
        on_written(ec, n);
      });
}

void SerialLink::on_written(boost::system::error_code ec, std::size_t n) {
  if (ec == boost::asio::error::operation_aborted || writes_.empty()) {
    writing_ = false;
    return;
  }
  if (!ec) {
    writes_.front().written += n;
    if (writes_.front().written < writes_.front().bytes.size()) return write_next();
  }
  CompletionHandler done = std::move(writes_.front().done);
  writes_.pop_front();
  if (ec) {
    writing_ = false;
    if (done) boost::asio::post(io_, [done] { done(DriverError::kLinkLost); });
    report_unplugged(ec);
    return;
  }
  if (done) boost::asio::post(io_, [done] { done({}); });
  write_next();
}

void SerialLink::fail_writes(DriverError error) {
  for (PendingWrite& pending : writes_) {
    if (pending.done)
      boost::asio::post(io_, [done = std::move(pending.done), error] { done(error); });
  }
  writes_.clear();
  writing_ = false;
}

void SerialLink::close() {
  boost::system::error_code ignored;
  if (descriptor_.is_open()) {
    descriptor_.cancel(ignored);
    descriptor_.close(ignored);
  }
  if (sp_port_) {
    sp_close(sp_port_);
    sp_free_port(sp_port_);
    sp_port_ = nullptr;
  }
  ++generation_;
  fail_writes(DriverError::kAborted);
  backend_ = SerialBackend::kNone;
}

}  // namespace flexcast::drivers
