#include "cell/cellctl/cellctl_verbs.h"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>
#include <thread>

#include "cell/api/api_token.h"
#include "cell/cellctl/cellctl_format.h"

namespace flexcast::cell {

using nlohmann::json;

namespace {

/// Maps a reply that is not a 2xx to an exit code, with one line on `err`; kExitOk for a 2xx.
int check_reply(const ClientReply& reply, std::ostream& err) {
  switch (reply.failure) {
    case ClientFailure::kNone:
      break;
    case ClientFailure::kBadUrl:
      err << "cellctl: " << reply.error << "\n";
      return kExitUsage;
    case ClientFailure::kConnect:
    case ClientFailure::kTimeout:
      err << "cellctl: " << reply.error << "\n";
      return kExitConnect;
    case ClientFailure::kConnection:
      err << "cellctl: " << reply.error << "\n";
      return kExitServer;
  }
  if (reply.http_status >= 200 && reply.http_status < 300) return kExitOk;
  const json doc = json::parse(reply.body, nullptr, false);
  std::string message = doc.is_object() ? doc.value("error", std::string()) : std::string();
  if (message.empty()) message = reply.body.substr(0, 200);
  if (doc.is_object() && doc.contains("field"))
    message += " (field " + doc["field"].get<std::string>() + ")";
  err << "cellctl: " << reply.http_status << ": " << message << "\n";
  if (reply.http_status == 401) return kExitUnauthorized;
  return reply.http_status < 500 ? kExitRefused : kExitServer;
}

/// GETs `path` and parses it; kExitOk with `doc` filled, or the exit code.
int get_json(const CellctlIo& io, const std::string& path, json& doc) {
  const ClientReply reply = io.client.get(path);
  if (const int code = check_reply(reply, io.err); code != kExitOk) return code;
  doc = json::parse(reply.body, nullptr, false);
  if (doc.is_discarded()) {
    io.err << "cellctl: the reply of " << path << " is not JSON\n";
    return kExitServer;
  }
  return kExitOk;
}

/// GETs `path` and prints it as JSON or through `format`.
int show(const CellctlIo& io, const std::string& path, bool as_json,
         std::string (*format)(const json&)) {
  json doc;
  if (const int code = get_json(io, path, doc); code != kExitOk) return code;
  io.out << (as_json ? doc.dump(2) + "\n" : format(doc));
  return kExitOk;
}

/// POSTs and prints the state the cell reports afterwards.
int post_and_report(const CellctlIo& io, const std::string& path, const json& body,
                    const std::string& done) {
  const ClientReply reply = io.client.post(path, body.dump());
  if (const int code = check_reply(reply, io.err); code != kExitOk) return code;
  const json doc = json::parse(reply.body, nullptr, false);
  io.out << done;
  if (doc.is_object() && doc.contains("state") && doc["state"].is_string())
    io.out << ": state " << doc["state"].get<std::string>();
  io.out << "\n";
  return kExitOk;
}

}  // namespace

std::string resolve_token(const std::string& token_file, const std::string& state_dir,
                          std::string& error) {
  error.clear();
  std::filesystem::path file = token_file;
  if (file.empty()) {
    if (const char* env = std::getenv("FLEXCAST_TOKEN"); env && *env) return env;
    file =
        token_path_in(state_dir.empty() ? default_state_dir() : std::filesystem::path(state_dir));
  }
  std::error_code ec;
  std::string token = read_token_file(file, ec);
  if (ec)
    error = "no token: cannot read " + file.string() + " (" + ec.message() +
            "); give --token-file, --state-dir or $FLEXCAST_TOKEN";
  return token;
}

int run_status(const CellctlIo& io, bool as_json) {
  return show(io, "/api/status", as_json, format_status);
}

int run_devices(const CellctlIo& io, bool as_json) {
  return show(io, "/api/devices", as_json, format_devices);
}

int run_prompts(const CellctlIo& io, bool as_json) {
  return show(io, "/api/prompts", as_json, format_prompts);
}

int run_submit(const CellctlIo& io, const std::string& job_dir, int replicas, int molds) {
  std::error_code ec;
  const auto absolute = std::filesystem::absolute(job_dir, ec).lexically_normal();
  const json body = {
      {"job_dir", ec ? job_dir : absolute.string()}, {"replicas", replicas}, {"molds", molds}};
  const ClientReply reply = io.client.post("/api/batches", body.dump());
  if (const int code = check_reply(reply, io.err); code != kExitOk) return code;
  const json doc = json::parse(reply.body, nullptr, false);
  io.out << "submitted";
  if (doc.is_object() && doc.contains("batch") && doc["batch"].is_object())
    io.out << " batch " << doc["batch"].value("id", json()).dump();
  io.out << ": " << replicas << " replicas on " << molds << " molds from "
         << body["job_dir"].get<std::string>() << "\n";
  return kExitOk;
}

int run_command(const CellctlIo& io, const std::string& name) {
  return post_and_report(io, "/api/commands/" + name, json::object(), name);
}

int run_confirm(const CellctlIo& io, const std::string& prompt_id, const std::string& answer) {
  return post_and_report(io, "/api/prompts/" + prompt_id, {{"answer", answer}},
                         "prompt " + prompt_id + " answered " + answer);
}

int run_wait(const CellctlIo& io, const WaitOptions& options) {
  using clock = std::chrono::steady_clock;
  const auto deadline = clock::now() + std::chrono::duration<double>(options.timeout_s);
  for (;;) {
    json doc;
    if (const int code = get_json(io, "/api/status", doc); code != kExitOk) return code;
    const std::string state = doc.value("state", std::string());
    if (options.until_ready) {
      if (doc.value("ready", true)) return kExitOk;
    } else if (!doc.contains("batch") || doc["batch"].is_null()) {
      io.err << "cellctl: no batch to wait for (state " << state << ")\n";
      return kExitRefused;
    }
    const int code = options.until_ready   ? -1
                     : state == "Complete" ? kExitOk
                     : state == "Held"     ? kExitHeld
                     : state == "Aborted"  ? kExitAborted
                     : state == "Stopped"  ? kExitStopped
                                           : -1;
    if (code >= 0) {
      io.out << format_status(doc);
      return code;
    }
    if (options.timeout_s > 0 && clock::now() >= deadline) {
      io.err << "cellctl: still " << (options.until_ready ? "starting" : state) << " after "
             << options.timeout_s << " s\n";
      return kExitWaitTimeout;
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(options.poll_s));
  }
}

}  // namespace flexcast::cell
