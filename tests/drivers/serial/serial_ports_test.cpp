// Finding serial ports: the usb:VID:PID[:SERIAL] selectors, and an enumeration that never lists
// a pseudo-terminal and never opens a port.
#include "drivers/serial/serial_ports.h"

#include <gtest/gtest.h>
#include <pty.h>
#include <sys/stat.h>
#include <unistd.h>

#include <string>
#include <vector>

namespace flexcast::drivers {
namespace {

TEST(DriversSerialPorts, UsbSelectorsAreParsedAndMatched) {
  std::vector<SerialPortInfo> ports(2);
  ports[0].path = "/dev/ttyUSB0";
  ports[0].usb_vid = 0x0403;
  ports[0].usb_pid = 0x6001;
  ports[0].usb_serial = "A1";
  ports[1].path = "/dev/ttyACM0";
  ports[1].usb_vid = 0x2341;
  ports[1].usb_pid = 0x0042;
  ports[1].usb_serial = "7533131";
  EXPECT_EQ(resolve_serial_port("usb:2341:0042", ports).path, "/dev/ttyACM0");
  EXPECT_EQ(resolve_serial_port("usb:0403:6001:A1", ports).path, "/dev/ttyUSB0");
  EXPECT_EQ(resolve_serial_port("/dev/pts/7", ports).path, "/dev/pts/7");
  EXPECT_FALSE(resolve_serial_port("usb:0403:6001:B2", ports).error.empty());
  EXPECT_FALSE(resolve_serial_port("usb:zz:0042", ports).error.empty());
  EXPECT_FALSE(resolve_serial_port("usb:2341", ports).error.empty());
}

TEST(DriversSerialPorts, EnumerationNeverListsPtys) {
  struct Pty {
    int master = -1, slave = -1;
    char name[256] = {};
    ~Pty() {
      if (slave >= 0) ::close(slave);
      if (master >= 0) ::close(master);
    }
  } pty;
  ASSERT_EQ(openpty(&pty.master, &pty.slave, pty.name, nullptr, nullptr), 0);
  const std::string pty_path = pty.name;
  const std::vector<SerialPortInfo> ports = list_serial_ports();  // lists, never opens
  if (ports.empty()) GTEST_SKIP() << "this machine has no serial port to enumerate";
  for (const SerialPortInfo& port : ports) {
    EXPECT_NE(port.path, pty_path);
    EXPECT_NE(port.path.rfind("/dev/pts/", 0), 0u) << port.path;
    struct stat info {};
    ASSERT_EQ(::stat(port.path.c_str(), &info), 0) << port.path << " is listed but does not exist";
    EXPECT_TRUE(S_ISCHR(info.st_mode)) << port.path << " is not a character device";
    EXPECT_FALSE(port.transport.empty()) << port.path;
    if (port.transport == "usb") {
      EXPECT_GE(port.usb_vid, 0) << port.path;
    }
  }
}

}  // namespace
}  // namespace flexcast::drivers
