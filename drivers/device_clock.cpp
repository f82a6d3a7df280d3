#include "drivers/device_clock.h"

#include "drivers/json_file.h"

namespace flexcast::drivers {

DeviceClock::DeviceClock(double time_scale)
    : time_scale_(time_scale > 0 ? time_scale : 1.0), origin_(std::chrono::steady_clock::now()) {}

std::chrono::steady_clock::time_point DeviceClock::now() const {
  const auto wall = std::chrono::steady_clock::now();
  if (time_scale_ == 1.0) return wall;
  const std::chrono::duration<double> scaled = (wall - origin_) * time_scale_;
  return origin_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(scaled);
}

double DeviceClock::seconds_between(std::chrono::steady_clock::time_point from,
                                    std::chrono::steady_clock::time_point to) {
  return std::chrono::duration<double>(to - from).count();
}

const DeviceClock& DeviceClock::steady() {
  static const DeviceClock clock(1.0);
  return clock;
}

TimeScaleRead read_time_scale(const std::string& endpoints_json_path) {
  TimeScaleRead result;
  const JsonFileRead read = read_json_file(endpoints_json_path);
  if (!read.error.empty()) {
    result.error = read.error;
    return result;
  }
  const nlohmann::json& json = read.json;
  if (!json.is_object()) {
    result.error = endpoints_json_path + " is not cellsim's endpoints.json (not a JSON object)";
    return result;
  }
  const auto it = json.find("time_scale");
  if (it == json.end()) return result;
  if (!it->is_number() || !(it->get<double>() > 0)) {
    result.error = endpoints_json_path + ": time_scale must be a number above 0";
    return result;
  }
  result.time_scale = it->get<double>();
  return result;
}

}  // namespace flexcast::drivers
