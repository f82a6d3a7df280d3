// The cell configuration: the shipped example reads, overrides apply, and a typo or a bad value
// is an error that names the key and its line.
#include <gtest/gtest.h>

#include <fstream>
#include <ostream>

#include "cell/config/cell_config.h"
#include "cell/controller/celld_options.h"

namespace flexcast::cell {
namespace {

const std::string kExample = std::string(FLEXCAST_SOURCE_DIR) + "/cell/examples/cell.toml";

TEST(CellConfig, TheShippedExampleReadsWithItsValues) {
  const ConfigResult r = read_cell_config(kExample);
  ASSERT_EQ(r.error, "");
  EXPECT_EQ(r.config.printer.port, "/dev/ttyACM0");
  EXPECT_EQ(r.config.modbus.line, "rtu:/dev/ttyUSB0:19200:8E1");
  EXPECT_EQ(r.config.dispenser_line(), r.config.tilt_line());  // one shared RTU line
  EXPECT_EQ(r.config.tilt.tray_capacity, 4);
  EXPECT_EQ(r.config.molds.wear_limit_casts, 50);
  EXPECT_EQ(r.config.journal_path(), "/var/lib/flexcast/journal.sqlite");
  EXPECT_EQ(r.config.token_path(), "/var/lib/flexcast/token");
  EXPECT_FALSE(r.config.printer.ejector);  // the operator clears the bed: bed-clear prompts
  EXPECT_DOUBLE_EQ(r.config.operator_timing.bed_clear_s, 30);
}

TEST(CellConfig, TheEjectorIsTrueOrFalse) {
  const ConfigResult fitted = parse_cell_config("[printer]\nejector = true\n", "c.toml", false);
  ASSERT_EQ(fitted.error, "");
  EXPECT_TRUE(fitted.config.printer.ejector);
}

TEST(CellConfig, CellsimProvidesTheDevicesOfAnEmptyConfiguration) {
  EXPECT_EQ(parse_cell_config("", "c.toml", false).error, "");
}

// A configuration with one mistake, and the whole message it must give.
struct BadConfig {
  const char* name;      // the mistake (the test's name)
  const char* text;      // the TOML text
  bool require_devices;  // false: as celld --sim reads it (devices may be missing)
  const char* error;     // the message: file, line, key and what is accepted
};

// How gtest, and so ctest's test list, shows a case: by its name.
void PrintTo(const BadConfig& c, std::ostream* out) {
  *out << c.name;
}

class CellConfigMistake : public ::testing::TestWithParam<BadConfig> {};

TEST_P(CellConfigMistake, IsAnErrorNamingTheKeyAndItsLine) {
  const BadConfig& c = GetParam();
  EXPECT_EQ(parse_cell_config(c.text, "c.toml", c.require_devices).error, c.error);
}

INSTANTIATE_TEST_SUITE_P(
    CellConfig, CellConfigMistake,
    ::testing::Values(
        BadConfig{"EjectorNotABoolean", "[printer]\n\nejector = 1\n", false,
                  "c.toml:3: printer.ejector: must be true or false"},
        BadConfig{"UnknownKey",
                  "[printer]\nport = \"/dev/ttyACM0\"\nbuad = 115200\n[modbus]\nline = "
                  "\"tcp:h:502\"\n",
                  true, "c.toml:3: printer.buad: unknown key (see cell/examples/cell.toml)"},
        BadConfig{"UnknownTable", "[printr]\nport = \"x\"\n", true,
                  "c.toml:1: printr: unknown key (see cell/examples/cell.toml)"},
        BadConfig{"WholeNumberOfTheWrongType", "[tilt]\n\ntray_capacity = \"four\"\n", false,
                  "c.toml:3: tilt.tray_capacity: must be a whole number"},
        BadConfig{"OutOfRange", "[molds]\nslots = 0\n", false,
                  "c.toml:2: molds.slots: must be between 1 and 256, got 0"},
        BadConfig{"NotANumber", "time_scale = true\n", false,
                  "c.toml:1: time_scale: must be a number"},
        BadConfig{"NoPrinterPort", "", true,
                  "c.toml: printer.port: required (a device path or usb:VID:PID)"},
        BadConfig{"NoModbusLine", "[printer]\nport = \"/dev/x\"\n", true,
                  "c.toml: modbus.line: required (or dispenser.line)"},
        BadConfig{
            "TheSameSlaveTwiceOnOneLine",
            "[printer]\nport = \"/dev/x\"\n[modbus]\nline = \"tcp:h:502\"\n[tilt]\nslave = 1\n",
            true, "c.toml: tilt.slave: must differ from dispenser.slave on a shared line"}),
    [](const ::testing::TestParamInfo<BadConfig>& info) { return std::string(info.param.name); });

TEST(CellConfig, ATomlSyntaxErrorNamesTheLine) {
  const ConfigResult r = parse_cell_config("[printer]\nport = \n", "c.toml");
  EXPECT_EQ(r.error.rfind("c.toml:2: ", 0), 0u) << r.error;
}

TEST(CellConfig, ALineThatIsNotModbusIsAnError) {
  EXPECT_NE(
      parse_cell_config("[printer]\nport = \"/dev/x\"\n[modbus]\nline = \"serial:x\"\n", "c.toml")
          .error.find("dispenser Modbus line"),
      std::string::npos);
}

TEST(CelldOptions, StateDirAndListenOverrideTheConfiguration) {
  std::vector<std::string> text = {"celld",  "--config", kExample,        "--state-dir",
                                   "/tmp/s", "--listen", "127.0.0.1:9000"};
  std::vector<char*> argv;
  for (std::string& t : text) argv.push_back(t.data());
  const CelldOptionsParse parsed = parse_celld_options(static_cast<int>(argv.size()), argv.data());
  ASSERT_EQ(parsed.error, "");
  CellConfig config;
  ASSERT_EQ(build_cell_config(parsed.options, config), "");
  EXPECT_EQ(config.state_dir, "/tmp/s");
  EXPECT_EQ(config.journal_path(), "/tmp/s/journal.sqlite");
  EXPECT_EQ(config.listen, "127.0.0.1:9000");
  EXPECT_EQ(config.printer.port, "/dev/ttyACM0");
}

TEST(CelldOptions, UsageErrorsSayWhatIsWrong) {
  auto error_of = [](std::vector<std::string> text) {
    std::vector<char*> argv;
    for (std::string& t : text) argv.push_back(t.data());
    return parse_celld_options(static_cast<int>(argv.size()), argv.data()).error;
  };
  EXPECT_EQ(error_of({"celld", "--sim"}), "--sim needs --state-dir DIR");
  EXPECT_EQ(error_of({"celld"}), "give --config FILE, --sim or --endpoints FILE");
  EXPECT_EQ(error_of({"celld", "--sim", "--state-dir", "d", "--auto-operator", "5,1.5"}),
            "--auto-operator S,FAULTY: FAULTY must be a fraction 0 <= f < 1, got '5,1.5'");
  EXPECT_EQ(error_of({"celld", "--config", "c", "--auto-operator", "5"}),
            "--auto-operator works with --sim or --endpoints only");
  EXPECT_EQ(error_of({"celld", "--sim", "--state-dir", "d", "--time-scale", "0"}),
            "--time-scale needs a positive number, got '0'");
  EXPECT_EQ(error_of({"celld", "--bogus"}), "unknown argument '--bogus'");
}

}  // namespace
}  // namespace flexcast::cell
