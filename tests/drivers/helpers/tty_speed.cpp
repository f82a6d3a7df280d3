#include "tests/drivers/helpers/tty_speed.h"

#include <asm/termbits.h>
#include <sys/ioctl.h>

namespace flexcast::drivers::testing {

TtySpeed read_tty_speed(int fd) {
  struct termios2 settings {};
  TtySpeed speed;
  if (ioctl(fd, TCGETS2, &settings) != 0) return speed;
  speed.ok = true;
  speed.custom = (settings.c_cflag & CBAUD) == BOTHER;
  speed.output_baud = settings.c_ospeed;
  speed.input_baud = settings.c_ispeed;
  return speed;
}

}  // namespace flexcast::drivers::testing
