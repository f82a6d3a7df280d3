#pragma once
// Marlin's replies, one line at a time, turned into events a host can act on. Pure: the caller
// splits the byte stream into lines (LineSplitter below) and feeds them in.

#include <optional>
#include <string>
#include <string_view>

namespace flexcast::marlin {

/// What kind of line the firmware sent.
enum class ResponseKind {
  kOk,              ///< `ok` (a command was processed), possibly with ADVANCED_OK fields or temps
  kResend,          ///< `Resend: n` or `rs n`: send again from line n
  kBusy,            ///< `busy: processing` keep-alive (with or without `echo:`)
  kPausedForUser,   ///< `busy: paused for user`
  kWait,            ///< `wait`: the firmware is idle and its queue is empty
  kEcho,            ///< any other `echo:` line (text holds what follows the prefix)
  kUnknownCommand,  ///< `echo:Unknown command: "X"` (text holds X)
  kError,           ///< `Error:` line; see ErrorKind
  kTemperature,     ///< a temperature report without `ok` (auto-report or M109/M190 wait)
  kStart,           ///< `start`: the firmware (re)booted; line numbers are back to 0
  kOther,           ///< anything else (banner text, position reports, garbage)
};

/// Which error an `Error:` line reports.
enum class ErrorKind {
  kNone,              ///< not an error line
  kChecksumMismatch,  ///< checksum mismatch, a Resend follows
  kWrongLineNumber,   ///< line number not last+1, a Resend follows
  kNoChecksum,        ///< numbered line without checksum, a Resend follows
  kThermalRunaway,    ///< heater runaway; the firmware halts
  kHeatingFailed,     ///< heater did not reach temperature in time; the firmware halts
  kMaxTemp,           ///< MAXTEMP triggered; the firmware halts
  kMinTemp,           ///< MINTEMP triggered; the firmware halts
  kKilled,            ///< `Printer halted. kill() called!`: halted until reset
  kOtherError,        ///< any other error text
};

/// Temperatures of one report, in °C (NaN-free: absent sensors have has_* false).
struct TemperatureReport {
  bool has_hotend = false;          ///< T: present
  double hotend_c = 0;              ///< measured hotend temperature, °C
  double hotend_target_c = 0;       ///< hotend set point, °C
  bool has_bed = false;             ///< B: present
  double bed_c = 0;                 ///< measured bed temperature, °C
  double bed_target_c = 0;          ///< bed set point, °C
  std::optional<int> hotend_power;  ///< @: heater PWM, 0..127 (Marlin's scale)
  std::optional<int> bed_power;     ///< B@: bed heater PWM, 0..127
  /// W: present: the report of an M109/M190 wait (seconds of residency left, or `?`), which
  /// proves the firmware is busy heating; auto-reports (M155) carry no W:.
  bool heating_wait = false;
};

/// One parsed line.
struct Response {
  ResponseKind kind = ResponseKind::kOther;      ///< what the line is
  ErrorKind error = ErrorKind::kNone;            ///< for kError: which error
  std::optional<long> line_number;               ///< Resend n, or ADVANCED_OK N, or Last Line: n
  std::optional<int> planner_free;               ///< ADVANCED_OK P: free planner blocks
  std::optional<int> queue_free;                 ///< ADVANCED_OK B: free command slots
  std::optional<TemperatureReport> temperature;  ///< temperatures when the line carries them
  std::string text;                              ///< the line's payload after its prefix
  /// True when the firmware stops executing after this line (kill, thermal errors).
  bool halts() const {
    return error == ErrorKind::kThermalRunaway || error == ErrorKind::kHeatingFailed ||
           error == ErrorKind::kMaxTemp || error == ErrorKind::kMinTemp ||
           error == ErrorKind::kKilled;
  }
};

/// Parses one line (without its newline; a trailing '\r' is ignored).
Response parse_response(std::string_view line);

/// Parses `T:200.0 /200.0 B:60.0 /60.0 ...` anywhere in `text`; nullopt when no T: or B:.
std::optional<TemperatureReport> parse_temperatures(std::string_view text);

/// A heater report as Marlin prints it (M105, M155, M109/M190 waits), without a W: part:
/// `T:200.00 /200.00 B:60.00 /60.00 @:20 B@:20`. The hotend and the bed are both written
/// (has_* are not looked at); absent powers are written 0.
std::string temperature_text(const TemperatureReport& report);

/// Splits a byte stream into lines; bytes of an unfinished line are kept for the next push.
class LineSplitter {
 public:
  /// Appends bytes; returns true when at least one complete line is available.
  bool push(std::string_view bytes);
  /// The next complete line without its "\n" (and "\r"), or nullopt when none is complete.
  std::optional<std::string> next_line();

 private:
  std::string pending_;
  std::size_t start_ = 0;
};

}  // namespace flexcast::marlin
