// First use of cellio and cellsim as a new integrator meets them (issue "First use without
// surprises"): bad paths get a message and exit 1 instead of an uncaught exception, a stale
// endpoints.json names the cellsim that is gone, a second cellsim on a state dir is refused, a
// rejected shot lists every limit, the messages after an e-stop point at the fix, the console
// leaves the printer's auto-report off, and every tool prints its version.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "tests/drivers/helpers/cellsim_process.h"

namespace flexcast::drivers {
namespace {

struct ToolRun {
  int code = -1;
  std::string output;  // stdout and stderr together
};

ToolRun run(const std::string& command_line) {
  const std::string command = command_line + " 2>&1";
  ToolRun result;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return result;
  std::array<char, 4096> buffer{};
  std::size_t n = 0;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
    result.output.append(buffer.data(), n);
  const int status = pclose(pipe);
  result.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

std::string cellio() {
  return std::string(FLEXCAST_BUILD_DIR) + "/drivers/cellio ";
}

std::filesystem::path fresh_dir() {
  std::string pattern =
      (std::filesystem::temp_directory_path() / "cellio_first_use_XXXXXX").string();
  return mkdtemp(pattern.data());
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

int count_lines(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

TEST(CellioFirstUse, EveryBadEndpointsPathGetsOneLineNamingItAndExitOne) {
  const std::filesystem::path dir = fresh_dir();
  std::ofstream(dir / "bad.json") << "{\"printer\": ";
  std::ofstream(dir / "other.json") << "[1, 2]";
  const std::pair<std::string, std::string> cases[] = {
      {dir.string(), "is a directory"},
      {(dir / "missing.json").string(), "does not exist"},
      {(dir / "bad.json").string(), "is not valid JSON"},
      {(dir / "other.json").string(), "is not cellsim's endpoints.json"}};
  for (const auto& [path, says] : cases) {
    for (const std::string& verb :
         {"dispenser --endpoints " + path + " status", "tilt --endpoints " + path + " status",
          "printer --endpoints " + path + " send M105", "estop --endpoints " + path,
          "ports --endpoints " + path}) {
      const ToolRun r = run(cellio() + verb);
      EXPECT_EQ(r.code, 1) << verb << "\n" << r.output;
      EXPECT_NE(r.output.find(says), std::string::npos) << verb << "\n" << r.output;
      EXPECT_NE(r.output.find(path), std::string::npos) << verb << "\n" << r.output;
      EXPECT_EQ(count_lines(r.output), 1) << verb << "\n" << r.output;
      EXPECT_EQ(r.output.find("terminate"), std::string::npos) << r.output;
    }
  }
  std::filesystem::remove_all(dir);
}

TEST(CellioFirstUse, EndpointsOfACellsimThatIsGoneSayItIsNotRunning) {
  // A cellsim that ran and stopped leaves its endpoints.json (and its unlocked lock file).
  testing::CellsimProcess sim;
  ASSERT_TRUE(sim.start({})) << sim.stderr_text();
  const nlohmann::json endpoints =
      nlohmann::json::parse(read_file(sim.state_dir / "endpoints.json"));
  const long pid = endpoints.at("pid").get<long>();
  sim.kill_now();
  const std::string path = (sim.state_dir / "endpoints.json").string();
  const ToolRun r = run(cellio() + "dispenser --endpoints " + path + " status");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("cellsim " + std::to_string(pid) + " is not running"), std::string::npos)
      << r.output;
}

TEST(CellioFirstUse, ASecondCellsimOnTheSameStateDirIsRefusedAndChangesNothing) {
  testing::CellsimProcess sim;
  ASSERT_TRUE(sim.start({})) << sim.stderr_text();
  const std::string before = read_file(sim.state_dir / "endpoints.json");
  const long pid = nlohmann::json::parse(before).at("pid").get<long>();
  const ToolRun second = run(testing::cellsim_binary() + " --state-dir " + sim.state_dir.string());
  EXPECT_EQ(second.code, 2) << second.output;
  EXPECT_NE(second.output.find("cellsim " + std::to_string(pid) + " is already running"),
            std::string::npos)
      << second.output;
  EXPECT_EQ(read_file(sim.state_dir / "endpoints.json"), before);
  // The first one still answers.
  const ToolRun status = run(cellio() + "dispenser --endpoints " +
                             (sim.state_dir / "endpoints.json").string() + " status");
  EXPECT_EQ(status.code, 0) << status.output;
}

TEST(CellioFirstUse, ARejectedShotListsEveryLimitAndAUsedIdSaysItRan) {
  testing::CellsimProcess sim;
  ASSERT_TRUE(sim.start({"--time-scale", "100"})) << sim.stderr_text();
  const std::string dispenser =
      cellio() + "dispenser --endpoints " + (sim.state_dir / "endpoints.json").string();
  for (const char* volume : {"-1", "0", "2500"}) {
    const ToolRun r = run(dispenser + " shot --volume-ml " + volume);
    EXPECT_EQ(r.code, 1) << volume << "\n" << r.output;
    for (const char* limit : {"--volume-ml 0.1..2000 ml", "--flow-ml-s 0.1..50 ml/s",
                              "--ratio parts 0.01..100", "--shot-id"}) {
      EXPECT_NE(r.output.find(limit), std::string::npos) << volume << "\n" << r.output;
    }
  }
  ASSERT_EQ(run(dispenser + " shot --volume-ml 2 --shot-id 3").code, 0);
  const ToolRun again = run(dispenser + " shot --volume-ml 2 --shot-id 3");
  EXPECT_EQ(again.code, 0) << again.output;
  EXPECT_NE(again.output.find("shot 3 already executed"), std::string::npos) << again.output;
  EXPECT_EQ(sim.log_lines("dispenser_shots.csv").size(), 2u);  // header + one shot
  // The flags of the dispenser may also follow its action.
  const ToolRun after =
      run(cellio() + "dispenser status --endpoints " + (sim.state_dir / "endpoints.json").string());
  EXPECT_EQ(after.code, 0) << after.output;
  EXPECT_NE(after.output.find("last_shot_id: 3"), std::string::npos) << after.output;
}

TEST(CellioFirstUse, AfterAnEstopTheMessagesPointAtTheFix) {
  testing::CellsimProcess sim;
  ASSERT_TRUE(sim.start({"--time-scale", "100"})) << sim.stderr_text();
  const std::string endpoints = " --endpoints " + (sim.state_dir / "endpoints.json").string();
  ASSERT_EQ(run(cellio() + "tilt" + endpoints + " home").code, 0);
  ASSERT_EQ(run(cellio() + "estop" + endpoints).code, 0);
  const ToolRun home = run(cellio() + "tilt" + endpoints + " home");
  EXPECT_EQ(home.code, 4) << home.output;
  EXPECT_NE(home.output.find("tilt ... clear"), std::string::npos) << home.output;
  EXPECT_EQ(home.output.find("not homed"), std::string::npos) << home.output;
  const ToolRun send = run(cellio() + "printer" + endpoints + " --timeout-s 0.5 send M105");
  EXPECT_EQ(send.code, 3) << send.output;
  EXPECT_NE(send.output.find("halted by M112"), std::string::npos) << send.output;
  EXPECT_NE(send.output.find("reset"), std::string::npos) << send.output;
  // Clearing the latch, then homing, brings the table back.
  EXPECT_EQ(run(cellio() + "tilt" + endpoints + " clear").code, 0);
  EXPECT_EQ(run(cellio() + "tilt" + endpoints + " home").code, 0);
}

TEST(CellioFirstUse, TheConsoleLeavesThePrintersAutoReportOff) {
  testing::CellsimProcess sim;
  ASSERT_TRUE(sim.start({"--time-scale", "100"})) << sim.stderr_text();
  const ToolRun send = run(cellio() + "printer --endpoints " +
                           (sim.state_dir / "endpoints.json").string() + " send M115");
  ASSERT_EQ(send.code, 0) << send.output;
  const std::vector<std::string> executed = sim.log_lines("printer_executed.gcode");
  ASSERT_FALSE(executed.empty());
  EXPECT_NE(executed.back().find("M155 S0"), std::string::npos) << executed.back();
}

TEST(CellioFirstUse, EveryToolPrintsItsVersionAndHelpSaysWhereDeviceFlagsGo) {
  for (const char* tool : {"drivers/cellio", "sim/cellsim", "cell/celld", "cell/cellctl/cellctl",
                           "planner/flexmold"}) {
    const ToolRun r = run(std::string(FLEXCAST_BUILD_DIR) + "/" + tool + " --version");
    EXPECT_EQ(r.code, 0) << tool << r.output;
    EXPECT_NE(r.output.find("(commit "), std::string::npos) << tool << r.output;
    EXPECT_EQ(count_lines(r.output), 1) << r.output;
  }
  for (const char* device : {"printer", "dispenser", "tilt", "estop"}) {
    const ToolRun help = run(cellio() + device + " --help");
    EXPECT_EQ(help.code, 0) << device;
    EXPECT_NE(help.output.find("--endpoints"), std::string::npos) << device << help.output;
    EXPECT_NE(help.output.find("go after the device's name"), std::string::npos) << help.output;
  }
}

}  // namespace
}  // namespace flexcast::drivers
