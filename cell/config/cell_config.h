#pragma once
// The cell's configuration (cell.toml, read with toml++): the printer, the Modbus line shared by
// the dispenser and the tilt table, the mold slots and tray, the journal and API, operator
// timings. Every key is read up front; a key nobody reads is an error naming it and its line.
// cell/examples/cell.toml is the commented reference.

#include <string>

namespace flexcast::cell {

/// The printer that prints mold supports.
struct PrinterConfig {
  std::string port;                 ///< device path or usb:VID:PID[:SERIAL]
  int baud = 115200;                ///< bits per second
  double response_timeout_s = 4.0;  ///< silence before an M105 poke, s
  double start_wait_s = 2.0;        ///< wait for the boot banner after opening, s
  bool ejector = false;             ///< an automatic ejector clears the bed (no bed-clear prompt)
};

/// The Modbus line and its timing.
struct ModbusConfig {
  std::string line;                   ///< rtu:PORT[:BAUD[:8E1]] or tcp:HOST:PORT
  double response_timeout_s = 0.2;    ///< wait for a reply, s
  int retries = 2;                    ///< retries of idempotent requests
  double reconnect_interval_s = 0.5;  ///< minimum time between connection attempts, s
};

/// The two-part resin dispenser (slave on the Modbus line).
struct DispenserConfig {
  int slave = 1;                ///< Modbus unit id
  std::string line;             ///< own Modbus line ("" = modbus.line)
  double purge_volume_ml = 15;  ///< pushed through the mixer after idling past the pot life, mL
  double reserve_ml = 20;       ///< per component kept in reserve below a shot's need, mL
};

/// The tilt table (slave on the Modbus line) and its tray.
struct TiltConfig {
  int slave = 2;                  ///< Modbus unit id
  std::string line;               ///< own Modbus line ("" = modbus.line)
  int tray_capacity = 4;          ///< molds rocked together
  double max_amplitude_deg = 20;  ///< largest swing either side the table allows, °
  double min_period_s = 0.5;      ///< shortest rocking period the table allows, s
  int max_cycles = 1000;          ///< most cycles of one rocking program
};

/// The mold slots.
struct MoldConfig {
  int slots = 8;              ///< molds the cell can hold
  int wear_limit_casts = 50;  ///< casts before a mold retires (prompt to fit a new one)
};

/// How long the operator's hand steps take (for the planned finish time), cell s.
struct OperatorConfig {
  double prepare_s = 60;       ///< prepare, seal and seat the molds of a tray
  double demold_s = 30;        ///< demold one replica and judge it
  double mold_change_s = 300;  ///< fit a new mold on a support
  double refill_s = 300;       ///< refill a resin reservoir
  double bed_clear_s = 30;     ///< take a printed support off the printer's bed
};

/// Everything celld needs.
struct CellConfig {
  std::string state_dir = "/var/lib/flexcast";  ///< journal, token and (with --sim) cellsim's state
  std::string journal;                    ///< SQLite journal path ("" = STATE_DIR/journal.sqlite)
  std::string listen = "127.0.0.1:8480";  ///< API address HOST:PORT
  std::string token_file;     ///< bearer token file ("" = STATE_DIR/token, written when missing)
  double time_scale = 1;      ///< device seconds per wall second (cellsim's time_scale)
  PrinterConfig printer;      ///< [printer]
  ModbusConfig modbus;        ///< [modbus]
  DispenserConfig dispenser;  ///< [dispenser]
  TiltConfig tilt;            ///< [tilt]
  MoldConfig molds;           ///< [molds]
  OperatorConfig operator_timing;  ///< [operator]
  /// The journal path with the default applied.
  std::string journal_path() const;
  /// The token file path with the default applied.
  std::string token_path() const;
  /// The Modbus line of the dispenser (its own or the shared one).
  std::string dispenser_line() const {
    return dispenser.line.empty() ? modbus.line : dispenser.line;
  }
  /// The Modbus line of the tilt table (its own or the shared one).
  std::string tilt_line() const { return tilt.line.empty() ? modbus.line : tilt.line; }
};

/// Outcome of reading a configuration.
struct ConfigResult {
  CellConfig config;  ///< valid when error is empty
  std::string error;  ///< "FILE:LINE: key: what is wrong"
};

/// Parses TOML text; `source` names it in errors (a file name). Without `require_devices` the
/// printer port and Modbus lines may be missing (celld --sim / --endpoints fills them in).
ConfigResult parse_cell_config(const std::string& text, const std::string& source,
                               bool require_devices = true);
/// Reads and parses a configuration file.
ConfigResult read_cell_config(const std::string& path, bool require_devices = true);
/// Checks values that need the whole configuration (ports given, ranges); "" when fine.
std::string validate_cell_config(const CellConfig& config, bool require_devices = true);

}  // namespace flexcast::cell
