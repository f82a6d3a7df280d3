#include "drivers/serial/serial_ports.h"

#include <libserialport.h>

#include <charconv>

namespace flexcast::drivers {
namespace {

std::string text_or_empty(const char* text) {
  return text ? std::string(text) : std::string();
}

std::optional<int> parse_hex16(std::string_view text) {
  int value = 0;
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value, 16);
  if (ec != std::errc() || ptr != text.data() + text.size() || text.empty() || value > 0xFFFF) {
    return std::nullopt;
  }
  return value;
}

}  // namespace

std::vector<SerialPortInfo> list_serial_ports() {
  std::vector<SerialPortInfo> result;
  sp_port** ports = nullptr;
  if (sp_list_ports(&ports) != SP_OK) return result;
  for (sp_port** p = ports; *p; ++p) {
    SerialPortInfo info;
    info.path = text_or_empty(sp_get_port_name(*p));
    info.description = text_or_empty(sp_get_port_description(*p));
    switch (sp_get_port_transport(*p)) {
      case SP_TRANSPORT_USB: {
        info.transport = "usb";
        sp_get_port_usb_vid_pid(*p, &info.usb_vid, &info.usb_pid);
        info.usb_serial = text_or_empty(sp_get_port_usb_serial(*p));
        info.manufacturer = text_or_empty(sp_get_port_usb_manufacturer(*p));
        info.product = text_or_empty(sp_get_port_usb_product(*p));
        break;
      }
      case SP_TRANSPORT_BLUETOOTH:
        info.transport = "bluetooth";
        break;
      case SP_TRANSPORT_NATIVE:
        info.transport = "native";
        break;
    }
    result.push_back(std::move(info));
  }
  sp_free_port_list(ports);
  return result;
}

ResolvedPort resolve_serial_port(std::string_view selector,
                                 const std::vector<SerialPortInfo>& ports) {
  if (selector.empty()) return {"", "empty port name"};
  if (selector.substr(0, 4) != "usb:") return {std::string(selector), ""};
  std::string_view rest = selector.substr(4);
  const auto colon = rest.find(':');
  if (colon == std::string_view::npos) {
    return {"", "usb selector must be usb:VID:PID[:SERIAL] with hex ids, got '" +
                    std::string(selector) + "'"};
  }
  const auto vid = parse_hex16(rest.substr(0, colon));
  std::string_view pid_and_serial = rest.substr(colon + 1);
  const auto colon2 = pid_and_serial.find(':');
  const auto pid = parse_hex16(pid_and_serial.substr(0, colon2));
  const std::string serial =
      colon2 == std::string_view::npos ? "" : std::string(pid_and_serial.substr(colon2 + 1));
  if (!vid || !pid) {
    return {"", "usb selector must be usb:VID:PID[:SERIAL] with hex ids, got '" +
                    std::string(selector) + "'"};
  }
  for (const SerialPortInfo& port : ports) {
    if (port.usb_vid == *vid && port.usb_pid == *pid &&
        (serial.empty() || port.usb_serial == serial)) {
      return {port.path, ""};
    }
  }
  return {"", "no serial port matches " + std::string(selector) + " (see `cellio ports`)"};
}

}  // namespace flexcast::drivers
