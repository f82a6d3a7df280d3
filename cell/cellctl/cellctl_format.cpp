#include "cell/cellctl/cellctl_format.h"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace flexcast::cell {

using nlohmann::json;

namespace {

std::string scalar(const json& value) {
  if (value.is_string()) return value.get<std::string>();
  if (value.is_number_float()) {
    char text[32];
    std::snprintf(text, sizeof text, "%.6g", value.get<double>());
    return text;
  }
  return value.dump();
}

std::string joined(const json& list) {
  if (!list.is_array()) return list.is_null() ? "-" : scalar(list);
  std::string text;
  for (const json& item : list) text.append(text.empty() ? "" : ",").append(scalar(item));
  return text.empty() ? "-" : text;
}

/// Appends `prefix.key=value` for every scalar below `object`.
void flatten(const json& object, const std::string& prefix, std::string& line) {
  for (const auto& [key, value] : object.items()) {
    const std::string name = prefix.empty() ? key : prefix + "." + key;
    if (value.is_object())
      flatten(value, name, line);
    else
      line.append(" ").append(name).append("=").append(value.is_array() ? joined(value)
                                                                        : scalar(value));
  }
}

}  // namespace

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds)) return "-";
  long total = std::lround(std::max(0.0, seconds));
  const long h = total / 3600, m = total % 3600 / 60, s = total % 60;
  char text[48];
  if (h > 0)
    std::snprintf(text, sizeof text, "%ld h %02ld min %02ld s", h, m, s);
  else if (m > 0)
    std::snprintf(text, sizeof text, "%ld min %02ld s", m, s);
  else
    std::snprintf(text, sizeof text, "%ld s", s);
  return text;
}

std::string format_status(const json& status) {
  std::ostringstream out;
  out << "state            " << status.value("state", std::string("?")) << "\n";
  if (!status.contains("batch") || !status["batch"].is_object()) {
    out << "batch            none\n";
    return out.str();
  }
  const json& b = status["batch"];
  auto field = [&](const char* key) { return b.contains(key) ? scalar(b[key]) : std::string("-"); };
  out << "batch            " << field("id");
  if (b.contains("job_dir")) out << "  (" << field("job_dir") << ")";
  out << "\n";
  out << "good             " << field("good") << " of " << field("target") << "\n";
  out << "faulty           " << field("faulty") << "\n";
  out << "shots            " << field("shots") << "\n";
  out << "molds            " << (b.contains("molds") ? joined(b["molds"]) : "-") << "\n";
  if (b.contains("planned_finish_s") && b["planned_finish_s"].is_number()) {
    const double finish_s = b["planned_finish_s"].get<double>();
    out << "planned finish   " << scalar(b["planned_finish_s"]) << " s ("
        << format_duration(finish_s) << ")\n";
  }
  return out.str();
}

std::string format_devices(const json& devices) {
  std::string text;
  if (!devices.is_object()) return devices.dump(2) + "\n";
  for (const auto& [name, device] : devices.items()) {
    std::string line;
    if (device.is_object())
      flatten(device, "", line);
    else
      line.append(" ").append(scalar(device));
    char head[32];
    std::snprintf(head, sizeof head, "%-10s", name.c_str());
    text.append(head).append(line).append("\n");
  }
  return text;
}

std::string format_prompts(const json& prompts) {
  if (!prompts.is_array() || prompts.empty()) return "no open prompts\n";
  std::string text = "ID        MOLDS     BUTTONS          TEXT\n";
  for (const json& p : prompts) {
    char row[96];
    std::snprintf(row, sizeof row, "%-9s %-9s %-16s ",
                  p.contains("id") ? scalar(p["id"]).c_str() : "-",
                  p.contains("molds") ? joined(p["molds"]).c_str() : "-",
                  p.contains("buttons") ? joined(p["buttons"]).c_str() : "-");
    text += row + (p.contains("text") ? scalar(p["text"]) : std::string()) + "\n";
  }
  return text;
}

}  // namespace flexcast::cell
