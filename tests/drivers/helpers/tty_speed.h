#pragma once
// Reads back the line speed a tty is set to, with Linux's termios2 (which also holds rates
// such as 250000 that have no Bxxx constant). Its own file: <asm/termbits.h> clashes with
// <termios.h>.

namespace flexcast::drivers::testing {

/// The line speed set on the tty behind `fd`.
struct TtySpeed {
  bool ok = false;           ///< false when `fd` is not a tty (TCGETS2 failed)
  bool custom = false;       ///< true when the rate is given in bit/s (BOTHER), not as a Bxxx code
  unsigned output_baud = 0;  ///< output speed, bit/s (only when `custom`)
  unsigned input_baud = 0;   ///< input speed, bit/s (only when `custom`)
};

/// Reads `fd`'s speed; on a pty master it is the slave's (the kernel answers for the slave).
TtySpeed read_tty_speed(int fd);

}  // namespace flexcast::drivers::testing
