// cellio's command line (CLI11): each device's flags and actions, mapped to the functions of
// cellio_commands.h. Every error, of the command line or of an input file, is one line on stderr
// and an exit code of CellioExit; nothing escapes run_cellio as an exception.
#include "drivers/cellio/cellio.h"

#include <CLI/CLI.hpp>
#include <exception>
#include <vector>

#include "drivers/cellio/cellio_commands.h"
#include "firmware_protocols/modbus/register_map.h"
#include "flexcast_version.h"

namespace flexcast::drivers {
namespace {

using namespace cellio;

constexpr const char* kFooter =
    "Exit codes: 0 ok, 1 usage error or bad input file, 2 port or endpoint cannot be opened "
    "(or cellsim is not running), 3 device does not answer or is not the expected device, "
    "4 device refused or failed (alarm, fault, halt, reset).\n"
    "A device's flags (--endpoints, --port, --modbus, ...) go after the device's name, before or "
    "after its action: cellio dispenser --endpoints DIR/endpoints.json status";

// Every flag and positional of one command line.
struct Flags {
  PortsFlags ports;
  PrinterFlags printer;
  DispenserFlags dispenser;
  TiltFlags tilt;
  EstopFlags estop;
};

void add_common(CLI::App& app, CommonFlags& common, bool modbus) {
  app.add_option("--endpoints", common.endpoints,
                 "take ports, endpoints and unit ids from cellsim's DIR/endpoints.json");
  app.add_option("--timeout-s", common.timeout_s,
                 "printer: silence before an M105 poke (default 4 s); Modbus: reply timeout "
                 "(default 0.5 s)")
      ->check(CLI::PositiveNumber);
  if (modbus) {
    app.add_option("--retries", common.retries,
                   "Modbus retries of idempotent requests after a timeout")
        ->check(CLI::Range(0, 10))
        ->capture_default_str();
  }
}

void add_modbus(CLI::App& app, ModbusFlags& where) {
  add_common(app, where.common, true);
  app.add_option("--modbus", where.modbus,
                 "rtu:PORT[:BAUD[:8E1]] (default 19200 8E1) or "
                 "tcp:HOST:PORT");
  app.add_option("--slave", where.slave, "Modbus unit id (default: dispenser 1, tilt table 2)")
      ->check(CLI::Range(modbus::kMinUnitId, modbus::kMaxUnitId));
}

// The actions of a device: subcommands after which the device's own flags may still come.
CLI::App* add_action(CLI::App& device, const std::string& name, const std::string& help) {
  CLI::App* action = device.add_subcommand(name, help)->fallthrough();
  action->footer(kFooter);
  return action;
}

void add_ports(CLI::App& app, Flags& f) {
  CLI::App* ports = app.add_subcommand("ports", "list the serial ports (USB ids, descriptions)");
  ports->add_flag("--json", f.ports.json, "print a JSON array");
  ports->add_option("--endpoints", f.ports.endpoints, "also list cellsim's printer pty");
}

void add_printer(CLI::App& app, Flags& f) {
  CLI::App* printer = app.add_subcommand(
      "printer",
      "a Marlin printer: on connect cellio sends M110 N0 (line numbers) and M155 S1 "
      "(temperature reports), and M155 S0 when it is done");
  printer->require_subcommand(1);
  PrinterFlags& p = f.printer;
  add_common(*printer, p.common, false);
  printer->add_option("--port", p.port, "serial device path or usb:VID:PID[:SERIAL]");
  printer->add_option("--baud", p.baud, "line rate")
      ->check(CLI::Range(300, 4000000))
      ->capture_default_str();
  printer->add_option("--window", p.window, "lines in flight")
      ->check(CLI::Range(1, 4))
      ->capture_default_str();
  printer
      ->add_option("--start-wait-s", p.start_wait_s,
                   "wait for the boot banner after opening (default 2 s; 0.1 s with "
                   "--endpoints)")
      ->check(CLI::NonNegativeNumber);
  add_action(*printer, "stream", "stream a G-code file, with progress")
      ->add_option("FILE", p.file, "the G-code file")
      ->required();
  add_action(*printer, "send", "send commands and print their replies")
      ->add_option("COMMAND", p.commands, "e.g. M105 'G28 X'")
      ->required();
}

void add_dispenser(CLI::App& app, Flags& f) {
  CLI::App* dispenser = app.add_subcommand("dispenser", "the two-part resin dispenser (Modbus)");
  dispenser->require_subcommand(1);
  DispenserFlags& d = f.dispenser;
  add_modbus(*dispenser, d.where);
  add_action(*dispenser, "status", "print its state, alarms, counters and reservoirs");
  add_action(*dispenser, "clear", "clear latched alarms");
  add_action(*dispenser, "stop", "stop any shot, prime or purge");
  CLI::App* shot = add_action(*dispenser, "shot", "pour one shot of mixed resin");
  shot->add_option("--volume-ml", d.volume_ml, "A+B volume, ml")->required();
  shot->add_option("--shot-id", d.shot_id,
                   "id of the shot (default: the last executed + 1); a used id pours nothing")
      ->check(CLI::Range(1L, 4294967295L));
  shot->add_option("--ratio", d.ratio, "A:B by volume, e.g. 1:1 or 100:45 (default 1:1)");
  shot->add_option("--flow-ml-s", d.flow_ml_s, "A+B flow, ml/s")->capture_default_str();
  add_action(*dispenser, "prime", "fill the mixer with fresh resin")
      ->add_option("--volume-ml", d.volume_ml, "volume, ml (default 5)");
  add_action(*dispenser, "purge", "push old resin out of the mixer")
      ->add_option("--volume-ml", d.volume_ml, "volume, ml (default 10)");
  CLI::App* refill = add_action(*dispenser, "refill", "record a refill of reservoir A or B");
  refill->add_option("PART", d.part, "A or B")->required()->check(CLI::IsMember({"A", "B"}));
  refill->add_option("--volume-ml", d.volume_ml, "volume added, ml")->required();
}

void add_tilt(CLI::App& app, Flags& f) {
  CLI::App* tilt = app.add_subcommand("tilt", "the tilt table that rocks the molds (Modbus)");
  tilt->require_subcommand(1);
  TiltFlags& t = f.tilt;
  add_modbus(*tilt, t.where);
  tilt->add_option("--speed-deg-s", t.speed_deg_s, "move speed, °/s (default 30)");
  add_action(*tilt, "status", "print its state, angle and counters");
  add_action(*tilt, "home", "reference the angle (needed after power-up and after clear)");
  add_action(*tilt, "stop", "stop any move");
  add_action(*tilt, "clear", "clear a latched fault or e-stop (then home)");
  add_action(*tilt, "move", "move to an angle")
      ->add_option("DEG", t.angle_deg, "target angle, ° (-45..45)")
      ->required();
  CLI::App* rock = add_action(*tilt, "rock", "rock about the current angle");
  rock->add_option("AMP_DEG", t.amplitude_deg, "amplitude, °")->required();
  rock->add_option("PERIOD_S", t.period_s, "period, s")->required();
  rock->add_option("CYCLES", t.cycles, "cycles")->required()->check(CLI::Range(1, 10000));
}

void add_estop(CLI::App& app, Flags& f) {
  CLI::App* estop = app.add_subcommand(
      "estop", "emergency stop: M112 to the printer and a stop to the Modbus devices, at once");
  EstopFlags& e = f.estop;
  add_common(*estop, e.common, true);
  estop->add_option("--port", e.port, "printer port");
  estop->add_option("--baud", e.baud, "printer line rate")->capture_default_str();
  estop
      ->add_option("--start-wait-s", e.start_wait_s,
                   "printer: wait for the boot banner after opening (default 2 s)")
      ->check(CLI::NonNegativeNumber);
  estop->add_option("--dispenser", e.dispenser, "dispenser endpoint");
  estop->add_option("--dispenser-slave", e.dispenser_slave, "its unit id")
      ->check(CLI::Range(modbus::kMinUnitId, modbus::kMaxUnitId));
  estop->add_option("--tilt", e.tilt, "tilt-table endpoint (the same RTU line shares one bus)");
  estop->add_option("--tilt-slave", e.tilt_slave, "its unit id")
      ->check(CLI::Range(modbus::kMinUnitId, modbus::kMaxUnitId));
}

// The action chosen under a device's subcommand.
std::string chosen_action(const CLI::App& device) {
  const auto chosen = device.get_subcommands();
  return chosen.empty() ? std::string() : chosen.front()->get_name();
}

int dispatch(const CLI::App& app, Flags& f, std::ostream& out, std::ostream& err) {
  const CLI::App* device = app.get_subcommands().front();
  const std::string name = device->get_name();
  if (name == "ports") return run_ports(f.ports, out);
  if (name == "estop") return run_estop(f.estop, out, err);
  if (name == "printer") {
    f.printer.action = chosen_action(*device);
    return run_printer(f.printer, out, err);
  }
  if (name == "dispenser") {
    f.dispenser.action = chosen_action(*device);
    return run_dispenser(f.dispenser, out, err);
  }
  f.tilt.action = chosen_action(*device);
  return run_tilt(f.tilt, out, err);
}

}  // namespace

int run_cellio(int argc, char** argv, std::ostream& out, std::ostream& err) {
  CLI::App app{"cellio: the FlexCast workcell's device console (printer, dispenser, tilt table)"};
  app.name("cellio");
  app.footer(kFooter);
  app.set_version_flag("--version", std::string("cellio ") + FLEXCAST_VERSION + " (commit " +
                                        FLEXCAST_GIT_COMMIT + ")");
  app.require_subcommand(1);
  Flags flags;
  add_ports(app, flags);
  add_printer(app, flags);
  add_dispenser(app, flags);
  add_tilt(app, flags);
  add_estop(app, flags);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForVersion& e) {
    out << e.what() << "\n";
    return kCellioOk;
  } catch (const CLI::Success& e) {  // --help
    return app.exit(e, out, err);
  } catch (const CLI::ParseError& e) {
    err << "cellio: " << e.what() << " (cellio --help for usage)\n";
    return kCellioUsage;
  }
  try {
    return dispatch(app, flags, out, err);
  } catch (const UsageError& e) {
    err << "cellio: " << e.message << "\n";
    return kCellioUsage;
  } catch (const UnreachableError& e) {
    err << "cellio: " << e.message << "\n";
    return kCellioUnreachable;
  } catch (const std::exception& e) {
    err << "cellio: unexpected error: " << e.what() << "\n";
    return kCellioDeviceFailed;
  }
}

}  // namespace flexcast::drivers
