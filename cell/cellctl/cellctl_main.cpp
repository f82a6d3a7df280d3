// cellctl: the operator's command line of the cell (cellctl --help). Each verb is a function of
// cellctl_verbs.h; this file is the CLI11 shell that maps flags to them.
#include <CLI/CLI.hpp>
#include <iostream>

#include "cell/api/api_routes.h"
#include "cell/cellctl/cellctl_dry_run.h"
#include "cell/cellctl/cellctl_verbs.h"
#include "flexcast_version.h"

namespace {

using namespace flexcast::cell;

constexpr const char* kExitCodes =
    "Exit codes: 0 ok (wait: Complete), 1 usage, 2 cannot reach the cell, 3 no or wrong token "
    "(401), 4 refused by the cell (400/404/409/413, its message on stderr), 5 cell error or bad "
    "reply, 6 dry-run: job folder unreadable or unplannable; wait: 10 Held, 11 Aborted, "
    "12 Stopped, 13 --timeout passed.";

/// The flags every verb that talks to the cell shares.
struct Connection {
  std::string url = "http://127.0.0.1:8480";
  std::string token_file;
  std::string state_dir;
  double timeout_s = 10;
};

int with_client(const Connection& c, const std::function<int(const CellctlIo&)>& verb) {
  if (!valid_api_url(c.url)) {
    std::cerr << "cellctl: --url " << c.url << " is not http://HOST[:PORT]\n";
    return kExitUsage;
  }
  std::string error;
  const std::string token = resolve_token(c.token_file, c.state_dir, error);
  if (token.empty()) {
    std::cerr << "cellctl: " << error << "\n";
    return kExitUnauthorized;
  }
  ClientOptions options;
  options.url = c.url;
  options.token = token;
  options.timeout = std::chrono::milliseconds(static_cast<long>(c.timeout_s * 1000));
  const ApiClient client(options);
  return verb(CellctlIo{client, std::cout, std::cerr});
}

// What the verbs' callbacks fill in: the flags of every verb, and the exit code of the one run.
struct Verbs {
  Connection connection;
  int code = kExitOk;
  std::string job_dir;
  int replicas = 0, molds = 0;
  bool as_json = false;
  std::string prompt_id;
  bool good = false, faulty = false;
  WaitOptions wait_options;
  DryRunFlags dry;
  void run(const std::function<int(const CellctlIo&)>& verb) {
    code = with_client(connection, verb);
  }
};

void add_connection_flags(CLI::App& app, Connection& c) {
  app.add_option("--url", c.url, "the cell API's base URL")->capture_default_str();
  app.add_option("--token-file", c.token_file,
                 "file holding the bearer token (default: $FLEXCAST_TOKEN, else STATE_DIR/token)");
  app.add_option("--state-dir", c.state_dir,
                 "celld's state directory, for its token file (default: $FLEXCAST_STATE_DIR, else "
                 "/var/lib/flexcast)");
  app.add_option("--request-timeout", c.timeout_s, "seconds one request may take")
      ->capture_default_str();
}

// submit: a batch from a planned job folder.
void add_submit_verb(CLI::App& app, Verbs& v) {
  auto* submit = app.add_subcommand(
      "submit", "submit a batch: JOB_DIR (from `flexmold plan`), replicas, molds");
  submit->add_option("JOB_DIR", v.job_dir, "job folder")->required();
  submit->add_option("--replicas", v.replicas, "good replicas wanted")->required();
  submit->add_option("--molds", v.molds, "molds to cast with")->required();
  submit->callback([&v] {
    v.run([&v](const CellctlIo& io) { return run_submit(io, v.job_dir, v.replicas, v.molds); });
  });
}

// The batch commands of the API (start, hold, ...), one verb each.
void add_command_verbs(CLI::App& app, Verbs& v) {
  for (const std::string& name : api_command_names()) {
    auto* command = app.add_subcommand(name, "send the " + name + " command to the batch");
    command->callback(
        [&v, name] { v.run([name](const CellctlIo& io) { return run_command(io, name); }); });
  }
}

// status, devices, prompts: what the cell reports.
void add_report_verbs(CLI::App& app, Verbs& v) {
  auto* status = app.add_subcommand("status", "the cell's state and the batch's counts");
  status->add_flag("--json", v.as_json,
                   "print the API's document (state, batch.{id,target,good,...})");
  status->callback(
      [&v] { v.run([&v](const CellctlIo& io) { return run_status(io, v.as_json); }); });
  auto* devices = app.add_subcommand("devices", "the printer, dispenser and tilt table");
  devices->add_flag("--json", v.as_json, "print the API's document");
  devices->callback(
      [&v] { v.run([&v](const CellctlIo& io) { return run_devices(io, v.as_json); }); });
  auto* prompts = app.add_subcommand("prompts", "the open operator prompts");
  prompts->add_flag("--json", v.as_json, "print the API's document");
  prompts->callback(
      [&v] { v.run([&v](const CellctlIo& io) { return run_prompts(io, v.as_json); }); });
}

// confirm and wait: the operator's answers and waiting for the batch.
void add_operator_verbs(CLI::App& app, Verbs& v) {
  auto* confirm = app.add_subcommand(
      "confirm", "answer an operator prompt (demold prompts: --good or --faulty)");
  confirm->add_option("ID", v.prompt_id, "prompt id (see `cellctl prompts`)")->required();
  auto* good_flag = confirm->add_flag("--good", v.good, "the demolded replica is good");
  confirm->add_flag("--faulty", v.faulty, "the demolded replica is faulty")->excludes(good_flag);
  confirm->callback([&v] {
    const std::string answer = v.good ? "good" : v.faulty ? "faulty" : "confirm";
    v.run([&v, answer](const CellctlIo& io) { return run_confirm(io, v.prompt_id, answer); });
  });
  auto* wait =
      app.add_subcommand("wait", "wait until the batch is Complete, Held, Aborted or Stopped");
  wait->add_option("--timeout", v.wait_options.timeout_s, "give up after S seconds (0: never)")
      ->capture_default_str();
  wait->add_option("--poll", v.wait_options.poll_s, "seconds between status requests")
      ->capture_default_str();
  wait->add_flag("--ready", v.wait_options.until_ready,
                 "wait only until celld has started up and takes commands (then exit 0)");
  wait->callback(
      [&v] { v.run([&v](const CellctlIo& io) { return run_wait(io, v.wait_options); }); });
}

void add_dry_run_verb(CLI::App& app, Verbs& v) {
  auto* dry_run = app.add_subcommand(
      "dry-run", "plan a batch without the cell: makespan, resin, filament, operator timeline");
  add_dry_run_flags(*dry_run, v.dry);
  dry_run->callback([&v] { v.code = run_dry_run_verb(v.dry, std::cout, std::cerr); });
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cellctl: run batches on the FlexCast casting cell (celld) from the command line"};
  app.footer(kExitCodes);
  app.set_version_flag("--version", std::string("cellctl ") + FLEXCAST_VERSION + " (commit " +
                                        FLEXCAST_GIT_COMMIT + ")");
  app.require_subcommand(1);
  Verbs verbs;
  add_connection_flags(app, verbs.connection);
  add_submit_verb(app, verbs);
  add_report_verbs(app, verbs);
  add_command_verbs(app, verbs);
  add_operator_verbs(app, verbs);
  add_dry_run_verb(app, verbs);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForVersion& e) {
    std::cout << e.what() << "\n";
    return kExitOk;
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitUsage;
  }
  return verbs.code;
}
