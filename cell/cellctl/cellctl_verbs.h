#pragma once
// The verbs of cellctl, one small function each, over the cell API (api_client.h). Each writes
// its result to `out`, one line of error to `err`, and returns cellctl's exit code.
//
//   verb ─► request ─► no reply? ─► 2 (cannot connect) / 5 (broken reply)
//                      401 ─► 3   other 4xx ─► 4 with the server's message   5xx ─► 5
//                      2xx ─► print (table or --json) ─► 0

#include <iosfwd>
#include <string>

#include "cell/cellctl/api_client.h"

namespace flexcast::cell {

/// cellctl's exit codes (also in `cellctl --help` and the README).
enum CellctlExit : int {
  kExitOk = 0,            ///< done (wait: the batch is Complete)
  kExitUsage = 1,         ///< bad command line
  kExitConnect = 2,       ///< the cell cannot be reached (refused, unresolvable, timeout)
  kExitUnauthorized = 3,  ///< 401, or no token found
  kExitRefused = 4,       ///< the cell refused the request (400, 404, 409, 413): its message
  kExitServer = 5,        ///< the cell failed (5xx) or its reply is not the API's
  kExitJob = 6,           ///< dry-run: the job folder cannot be read or planned
  kExitHeld = 10,         ///< wait: the batch is Held
  kExitAborted = 11,      ///< wait: the batch is Aborted
  kExitStopped = 12,      ///< wait: the batch is Stopped
  kExitWaitTimeout = 13,  ///< wait: --timeout passed first
};

/// What a verb talks through.
struct CellctlIo {
  const ApiClient& client;  ///< the cell
  std::ostream& out;        ///< results
  std::ostream& err;        ///< errors, one line each
};

/// The token to send: `token_file` if given, else $FLEXCAST_TOKEN, else STATE_DIR/token with
/// STATE_DIR = `state_dir` or default_state_dir(); "" with `error` set when none is found.
std::string resolve_token(const std::string& token_file, const std::string& state_dir,
                          std::string& error);

/// `status [--json]`: state and batch counts.
int run_status(const CellctlIo& io, bool as_json);
/// `devices [--json]`: one line per device.
int run_devices(const CellctlIo& io, bool as_json);
/// `prompts [--json]`: the open operator prompts.
int run_prompts(const CellctlIo& io, bool as_json);
/// `submit JOB_DIR --replicas N --molds M` (JOB_DIR made absolute: celld has its own cwd).
int run_submit(const CellctlIo& io, const std::string& job_dir, int replicas, int molds);
/// `start`, `hold`, ... `estop`.
int run_command(const CellctlIo& io, const std::string& name);
/// `confirm ID [--good|--faulty]`: answer "confirm", "good" or "faulty".
int run_confirm(const CellctlIo& io, const std::string& prompt_id, const std::string& answer);

/// Options of `wait`.
struct WaitOptions {
  double timeout_s = 0;      ///< give up after this long, s (0: wait for ever)
  double poll_s = 0.5;       ///< time between status requests, s
  bool until_ready = false;  ///< wait only until celld has started up (status `ready`), exit 0
};
/// `wait [--timeout S] [--ready]`: until the batch is Complete (0), Held (10), Aborted (11) or
/// Stopped (12); with --ready, until celld has reconciled with its devices and takes commands (0).
int run_wait(const CellctlIo& io, const WaitOptions& options);

}  // namespace flexcast::cell
