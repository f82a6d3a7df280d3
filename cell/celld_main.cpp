// celld: the workcell daemon. Reads the configuration (or starts/attaches to cellsim), opens the
// journal, activates the devices and runs the batch controller on one io_context thread; every
// controller event is printed to stdout as one JSON line.
#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <filesystem>
#include <iostream>

#include "cell/api/api_token.h"
#include "cell/api/http_server.h"
#include "cell/controller/cell_devices.h"
#include "cell/controller/celld_options.h"
#include "cell/controller/controller.h"
#include "cell/controller/sim_launcher.h"
#include "flexcast_version.h"

namespace {

using namespace flexcast::cell;

// The device endpoints of --sim / --endpoints; "" or what is wrong.
std::string attach_devices(const CelldOptions& options, CellConfig& config, pid_t& started_sim) {
  std::string endpoints = options.endpoints_path;
  if (options.sim) {
    SimOptions sim;
    sim.cellsim = find_cellsim();
    sim.state_dir = config.state_dir;
    sim.time_scale = options.time_scale;
    sim.faults = options.faults;
    sim.seed = options.seed;
    const SimLaunch launch = start_or_reuse_cellsim(sim);
    if (!launch.error.empty()) return launch.error;
    started_sim = launch.started;
    endpoints = launch.endpoints;
  }
  if (endpoints.empty()) return validate_cell_config(config);
  return apply_endpoints(endpoints, config);
}

int run(const CelldOptions& options) {
  CellConfig config;
  if (const std::string e = build_cell_config(options, config); !e.empty()) {
    std::cerr << "celld: " << e << "\n";
    return 1;
  }
  std::error_code ec;
  std::filesystem::create_directories(config.state_dir, ec);
  if (ec) {
    std::cerr << "celld: cannot create the state directory " << config.state_dir << ": "
              << ec.message() << "\n";
    return 2;
  }
  pid_t started_sim = -1;
  if (const std::string e = attach_devices(options, config, started_sim); !e.empty()) {
    std::cerr << "celld: " << e << "\n";
    return 2;
  }
  boost::asio::io_context io;
  CellDevices devices(io, config);
  ControllerOptions controller_options;
  controller_options.config = config;
  controller_options.auto_operator = options.auto_operator;
  Controller controller(io, devices, controller_options);
  controller.subscribe([](const nlohmann::json& event) { std::cout << event.dump() << std::endl; });
  std::string error;
  if (!controller.open(error)) {
    std::cerr << "celld: " << error << "\n";
    stop_cellsim(started_sim);
    return 2;
  }
  ApiServerOptions api_options;
  if (!parse_listen_address(config.listen, api_options)) {
    std::cerr << "celld: listen: must be HOST:PORT, got '" << config.listen << "'\n";
    return 1;
  }
  api_options.token = load_or_create_token(config.token_file, config.state_dir, ec);
  if (ec) {
    std::cerr << "celld: token: " << ec.message() << " (" << config.token_path() << ")\n";
    return 2;
  }
  ApiServer api(io, controller, api_options);
  boost::system::error_code bind_error;
  api.start(bind_error);
  if (bind_error) {
    std::cerr << "celld: cannot listen on " << config.listen << ": " << bind_error.message()
              << "\n";
    return 2;
  }
  std::cout << nlohmann::json{{"type", "celld"},
                              {"journal", config.journal_path()},
                              {"state_dir", config.state_dir},
                              {"listen", config.listen},
                              {"port", api.port()},
                              {"time_scale", config.time_scale}}
                   .dump()
            << std::endl;
  boost::asio::signal_set signals(io, SIGINT, SIGTERM);
  signals.async_wait([&](boost::system::error_code, int) {
    api.stop();
    controller.close();
    devices.deactivate();
    io.stop();
  });
  io.run();
  stop_cellsim(started_sim);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && std::string(argv[1]) == "--version") {
    std::cout << "celld " << FLEXCAST_VERSION << " (commit " << FLEXCAST_GIT_COMMIT << ")\n";
    return 0;
  }
  const CelldOptionsParse parsed = parse_celld_options(argc, argv);
  if (parsed.options.help) {
    std::cout << celld_help();
    return 0;
  }
  if (!parsed.error.empty()) {
    std::cerr << "celld: " << parsed.error << "\n" << celld_usage();
    return 1;
  }
  return run(parsed.options);
}
