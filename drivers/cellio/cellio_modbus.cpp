// cellio dispenser and cellio tilt: one action on a Modbus device, then its status.
#include <cstdio>
#include <iomanip>

#include "drivers/cellio/cellio_commands.h"
#include "drivers/dispenser/modbus_dispenser.h"
#include "drivers/tilt/modbus_tilt_table.h"
#include "firmware_protocols/modbus/dispenser_registers.h"
#include "firmware_protocols/modbus/register_map.h"

namespace flexcast::drivers::cellio {
namespace {

namespace d = modbus::dispenser;

// "volume 0.1..2000 ml": a set point's accepted range, from the dispenser's register map.
std::string accepted_range(std::uint16_t address, const char* what, std::string_view unit,
                           const char* unit_text) {
  const modbus::RegisterSpec& spec =
      *modbus::find_register(modbus::RegisterTable(d::kRegisters), address);
  char text[96];
  std::snprintf(text, sizeof text, "%s %g..%g %s", what, modbus::value_in(spec, spec.min_raw, unit),
                modbus::value_in(spec, spec.max_raw, unit), unit_text);
  return text;
}

// Endpoint and unit id of `device` ("dispenser" or "tilt") from --modbus/--slave or --endpoints.
std::pair<std::string, int> modbus_target(const ModbusFlags& flags, const std::string& device) {
  std::string endpoint = flags.modbus;
  int slave = device == "dispenser" ? 1 : 2;
  if (!flags.common.endpoints.empty()) {
    const CellsimEndpoints e = read_cellsim_endpoints(flags.common.endpoints);
    if (endpoint.empty()) endpoint = device == "dispenser" ? e.dispenser : e.tilt;
    slave = device == "dispenser" ? e.dispenser_slave : e.tilt_slave;
  }
  if (endpoint.empty())
    throw UsageError{device +
                     " needs --modbus rtu:PORT[:BAUD[:8E1]]|tcp:HOST:PORT (or --endpoints "
                     "FILE)"};
  return {endpoint, flags.slave.value_or(slave)};
}

std::string describe(std::error_code ec, const std::string& device, const ModbusBus& bus,
                     int slave) {
  const std::string where =
      device + " (slave " + std::to_string(slave) + " on " + bus.endpoint().to_string() + ")";
  if (ec == make_error_code(DriverError::kNotConnected)) return "cannot connect to " + where;
  if (ec == make_error_code(DriverError::kTimeout)) return where + " does not answer";
  if (ec == make_error_code(DriverError::kWrongDevice))
    return where + " is not a FlexCast " + device;
  return where;
}

template <typename List>
void print_list(std::ostream& out, const char* name, const List& items) {
  out << name << ": ";
  if (items.empty()) out << "none";
  for (std::size_t i = 0; i < items.size(); ++i) out << (i ? ", " : "") << items[i];
  out << "\n";
}

void print_status(std::ostream& out, const DispenserStatus& s) {
  out << std::fixed << std::setprecision(3) << "state: " << to_string(s.state) << "\n";
  print_list(out, "alarms", s.alarms);
  print_list(out, "warnings", s.warnings);
  out << "last_shot_id: " << s.last_shot_id << "\nshot_counter: " << s.shot_counter
      << "\nreservoir_a_ml: " << s.reservoir_a_ml << "\nreservoir_b_ml: " << s.reservoir_b_ml
      << "\nreservoir_capacity_ml: " << s.reservoir_capacity_ml << "\ntotal_a_ml: " << s.total_a_ml
      << "\ntotal_b_ml: " << s.total_b_ml << "\npressure_bar: " << std::setprecision(2)
      << s.pressure_bar << "\nshot_dispensed_ml: " << std::setprecision(3) << s.shot_dispensed_ml
      << "\n";
}

void print_status(std::ostream& out, const TiltStatus& s) {
  out << std::fixed << std::setprecision(2) << "state: " << to_string(s.state)
      << "\nhomed: " << (s.homed ? "yes" : "no") << "\nangle_deg: " << s.angle_deg
      << "\nvelocity_deg_per_s: " << s.velocity_deg_per_s << "\nfault_code: " << s.fault_code
      << "\nmove_counter: " << s.move_counter << "\nrock_cycles_done: " << s.rock_cycles_done
      << "\n";
}

std::error_code run_shot(boost::asio::io_context& io, ModbusDispenser& dispenser,
                         const DispenserFlags& flags, std::ostream& out, std::ostream& err) {
  ShotRequest shot;
  shot.volume_ml = *flags.volume_ml;
  shot.flow_ml_per_s = flags.flow_ml_s;
  if (!flags.ratio.empty()) std::tie(shot.ratio_a, shot.ratio_b) = parse_ratio(flags.ratio);
  const std::uint32_t last = dispenser.read().last_shot_id;
  shot.shot_id = static_cast<std::uint32_t>(flags.shot_id.value_or(static_cast<long>(last) + 1));
  bool done = false;
  std::error_code result;
  ShotResult r;
  dispenser.shot(shot, [&](std::error_code ec, const ShotResult& res) {
    result = ec;
    r = res;
    done = true;
  });
  run_until(io, done);
  if (result == make_error_code(DriverError::kBadArgument)) {
    throw UsageError{
        "shot rejected: it needs " + accepted_range(d::kShotVolumeUl, "--volume-ml", "mL", "ml") +
        ", " + accepted_range(d::kFlowRateUlPerS, "--flow-ml-s", "mL/s", "ml/s") + ", " +
        accepted_range(d::kRatioA, "--ratio parts", "parts", "") +
        "each, and a --shot-id from 1 (the last executed id is " + std::to_string(last) + ")"};
  }
  if (result && !r.message.empty()) err << "cellio: " << r.message << "\n";
  if (r.already_executed) {
    out << "shot " << r.shot_id << " already executed; nothing poured\n";
  } else if (!result) {
    out << "shot " << r.shot_id << ": " << std::fixed << std::setprecision(3) << r.dispensed_ml
        << " ml (start attempts " << r.start_attempts << ", read-backs " << r.readbacks << ")\n";
  }
  return result;
}

std::error_code run_refill(boost::asio::io_context& io, ModbusDispenser& dispenser,
                           const DispenserFlags& flags, std::ostream& out, std::ostream& err) {
  const ResinPart part = flags.part == "A" ? ResinPart::kA : ResinPart::kB;
  const double volume = *flags.volume_ml;
  const DispenserStatus before = dispenser.read();
  const std::error_code result =
      wait_for(io, [&](CompletionHandler h) { dispenser.refill(part, volume, h); });
  const DispenserStatus& after = dispenser.read();
  const double level_before = part == ResinPart::kA ? before.reservoir_a_ml : before.reservoir_b_ml;
  const double level = part == ResinPart::kA ? after.reservoir_a_ml : after.reservoir_b_ml;
  out << std::fixed << std::setprecision(1);
  if (result == make_error_code(DriverError::kBadArgument)) {
    err << "cellio: refill " << flags.part << " by " << volume
        << " ml refused: the reservoir holds " << std::fixed << std::setprecision(1) << level_before
        << " of " << after.reservoir_capacity_ml << " ml\n";
  } else if (!result) {
    out << "reservoir " << flags.part << ": " << level << " of " << after.reservoir_capacity_ml
        << " ml\n";
  }
  return result;
}

}  // namespace

int run_dispenser(const DispenserFlags& flags, std::ostream& out, std::ostream& err) {
  if ((flags.action == "shot" || flags.action == "refill") && !flags.volume_ml)
    throw UsageError{"dispenser " + flags.action + " needs --volume-ml V"};
  if (flags.action == "refill" && !(*flags.volume_ml > 0))
    throw UsageError{"refill --volume-ml must be above 0"};
  const auto [endpoint, slave] = modbus_target(flags.where, "dispenser");
  boost::asio::io_context io;
  ModbusBus bus(io, bus_options(flags.where.common, endpoint));
  bus.start();
  ModbusDispenserOptions options;
  options.clock = cell_clock(flags.where.common);
  options.slave_id = slave;
  options.watchdog_ms = 0;  // a console leaves the device without a host afterwards
  ModbusDispenser dispenser(io, bus, options);
  dispenser.set_event_handler([&](const DeviceEvent& e) {
    if (e.kind == EventKind::kAlarm) err << "cellio: " << e.message << "\n";
  });
  if (flags.action == "stop") {
    const std::error_code ec = wait_for(io, [&](CompletionHandler h) { dispenser.stop(h); });
    if (ec) return fail(err, ec, describe(ec, "dispenser", bus, slave));
    out << "dispenser stopped\n";
    return kCellioOk;
  }
  if (const std::error_code ec = wait_for(io, [&](CompletionHandler h) { dispenser.activate(h); }))
    return fail(err, ec, describe(ec, "dispenser", bus, slave));
  std::error_code result;
  if (flags.action == "status") {
    print_status(out, dispenser.read());
  } else if (flags.action == "shot") {
    result = run_shot(io, dispenser, flags, out, err);
  } else if (flags.action == "prime" || flags.action == "purge") {
    const bool prime = flags.action == "prime";
    const double volume = flags.volume_ml.value_or(prime ? 5 : 10);
    result = wait_for(io, [&](CompletionHandler h) {
      prime ? dispenser.prime(volume, h) : dispenser.purge(volume, h);
    });
    if (result == make_error_code(DriverError::kBadArgument))
      throw UsageError{flags.action + " needs " +
                       accepted_range(d::kPurgeVolumeUl, "--volume-ml", "mL", "ml") + " above 0"};
    if (!result) out << flags.action << " of " << volume << " ml done\n";
  } else if (flags.action == "refill") {
    result = run_refill(io, dispenser, flags, out, err);
    if (result == make_error_code(DriverError::kBadArgument)) return kCellioDeviceFailed;
  } else if (flags.action == "clear") {
    result = wait_for(io, [&](CompletionHandler h) { dispenser.clear_alarms(h); });
    if (!result) out << "alarms cleared\n";
    if (result == make_error_code(DriverError::kDeviceAlarm)) {
      err << "cellio: alarm cause still present: ";
      for (const std::string& a : dispenser.read().alarms) err << a << "; ";
      err << "\n";
    }
  }
  if (result) return fail(err, result, "dispenser " + flags.action);
  return kCellioOk;
}

int run_tilt(const TiltFlags& flags, std::ostream& out, std::ostream& err) {
  const auto [endpoint, slave] = modbus_target(flags.where, "tilt");
  boost::asio::io_context io;
  ModbusBus bus(io, bus_options(flags.where.common, endpoint));
  bus.start();
  ModbusTiltTableOptions options;
  options.clock = cell_clock(flags.where.common);
  options.slave_id = slave;
  options.speed_deg_per_s = flags.speed_deg_s.value_or(options.speed_deg_per_s);
  ModbusTiltTable tilt(io, bus, options);
  if (tilt.configure() != ReturnType::kOk) throw UsageError{"--speed-deg-s must be 0.1..90"};
  tilt.set_event_handler([&](const DeviceEvent& e) {
    if (e.kind == EventKind::kFault) err << "cellio: " << e.message << "\n";
  });
  if (flags.action == "stop") {
    const std::error_code ec = wait_for(io, [&](CompletionHandler h) { tilt.stop(h); });
    if (ec) return fail(err, ec, describe(ec, "tilt table", bus, slave));
    out << "tilt table stopped\n";
    return kCellioOk;
  }
  if (const std::error_code ec = wait_for(io, [&](CompletionHandler h) { tilt.activate(h); }))
    return fail(err, ec, describe(ec, "tilt table", bus, slave));
  std::error_code result;
  if (flags.action == "home") {
    result = wait_for(io, [&](CompletionHandler h) { tilt.home(h); });
  } else if (flags.action == "move") {
    result = wait_for(io, [&](CompletionHandler h) { tilt.move_to(flags.angle_deg, h); });
    if (result == make_error_code(DriverError::kBadArgument))
      throw UsageError{"move DEG must be -45..45"};
  } else if (flags.action == "rock") {
    RockProgram program;
    program.amplitude_deg = flags.amplitude_deg;
    program.period_s = flags.period_s;
    program.cycles = flags.cycles;
    result = wait_for(io, [&](CompletionHandler h) { tilt.rock(program, h); });
    if (result == make_error_code(DriverError::kBadArgument)) {
      throw UsageError{
          "rock needs AMP_DEG 0..30 (within ±45° of the current angle), PERIOD_S 0.2..60, "
          "and a peak speed AMP×2π/PERIOD of at most 90°/s"};
    }
  } else if (flags.action == "clear") {
    result = wait_for(io, [&](CompletionHandler h) { tilt.clear(h); });
  }
  if (result == make_error_code(DriverError::kRejected)) {
    const TiltStatus& t = tilt.read();
    const bool latched = t.state == TiltState::kFault || t.state == TiltState::kEstopped;
    err << "cellio: tilt " << flags.action << ": refused in state " << to_string(t.state)
        << (latched   ? " (the latch needs `cellio tilt ... clear` first, then home)"
            : t.homed ? ""
                      : " (not homed: run `cellio tilt ... home` first)")
        << "\n";
    return kCellioDeviceFailed;
  }
  if (result) return fail(err, result, "tilt " + flags.action);
  print_status(out, tilt.read());
  return kCellioOk;
}

}  // namespace flexcast::drivers::cellio
