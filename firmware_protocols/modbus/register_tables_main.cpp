// register_tables: prints a device's register table as CSV or Markdown.
//   register_tables dispenser|tilt_table [--markdown]
// Exit codes: 0 printed, 1 usage error.
#include <cstdio>
#include <string>
#include <string_view>

#include "firmware_protocols/modbus/dispenser_registers.h"
#include "firmware_protocols/modbus/tilt_registers.h"

int main(int argc, char** argv) {
  using namespace flexcast::modbus;
  if (argc < 2 || argc > 3 || (argc == 3 && std::string_view(argv[2]) != "--markdown")) {
    std::fprintf(stderr, "usage: register_tables dispenser|tilt_table [--markdown]\n");
    return 1;
  }
  const std::string_view device = argv[1];
  RegisterTable table;
  if (device == "dispenser") {
    table = dispenser::kRegisters;
  } else if (device == "tilt_table") {
    table = tilt::kRegisters;
  } else {
    std::fprintf(stderr, "register_tables: unknown device '%s' (dispenser or tilt_table)\n",
                 argv[1]);
    return 1;
  }
  const std::string text = argc == 3 ? to_markdown_table(table) : to_csv(table);
  std::fwrite(text.data(), 1, text.size(), stdout);
  return 0;
}
