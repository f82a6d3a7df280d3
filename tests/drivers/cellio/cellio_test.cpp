// The cellio console as integrators run it: the real binary against the real cellsim (and a
// silent pty), checking output and the documented exit codes.
#include "drivers/cellio/cellio.h"

#include <gtest/gtest.h>

#include <pty.h>
#include <sys/wait.h>
#include <unistd.h>
#include <boost/asio/io_context.hpp>

#include <array>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "drivers/serial/serial_link.h"
#include "tests/drivers/helpers/cellsim_process.h"
#include "tests/drivers/helpers/hil.h"
#include "tests/helpers/scratch_dir.h"

namespace flexcast::drivers {
namespace {

struct CellioRun {
  int code = -1;
  std::string output;  // stdout and stderr together
};

CellioRun cellio(const std::string& arguments) {
  const std::string command =
      std::string(FLEXCAST_BUILD_DIR) + "/drivers/cellio " + arguments + " 2>&1";
  CellioRun run;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return run;
  std::array<char, 4096> buffer{};
  std::size_t n = 0;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
    run.output.append(buffer.data(), n);
  const int status = pclose(pipe);
  run.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

// Each test gets a cellsim of its own: shot ids, reservoir levels and latched e-stops of one
// test never reach another, in any order (--gtest_shuffle) or alone (ctest runs each alone).
class DriversCellio : public ::testing::Test {
 protected:
  void SetUp() override { start_sim({}); }
  // (Re)starts this test's cellsim at time scale 100 with `args` added.
  void start_sim(const std::vector<std::string>& args) {
    sim_ = std::make_unique<testing::CellsimProcess>();
    std::vector<std::string> all = {"--time-scale", "100"};
    all.insert(all.end(), args.begin(), args.end());
    ASSERT_TRUE(sim_->start(all)) << sim_->stderr_text();
    endpoints_ = "--endpoints " + (sim_->state_dir / "endpoints.json").string();
  }
  std::unique_ptr<testing::CellsimProcess> sim_;
  std::string endpoints_;
};

TEST_F(DriversCellio, HelpAndBadArgumentsExitWithUsage) {
  CellioRun help = cellio("--help");
  EXPECT_EQ(help.code, kCellioOk);
  EXPECT_NE(help.output.find("estop"), std::string::npos);
  for (const char* bad :
       {"", "bogus", "printer", "printer --port", "dispenser --modbus udp:1:2 status",
        "tilt --modbus tcp:127.0.0.1:1502 move", "tilt --modbus tcp:127.0.0.1:1502 move abc",
        "dispenser --modbus tcp:127.0.0.1:1502 shot", "ports --frobnicate"}) {
    CellioRun run = cellio(bad);
    EXPECT_EQ(run.code, kCellioUsage) << bad << "\n" << run.output;
    EXPECT_EQ(run.output.rfind("cellio: ", 0), 0u) << run.output;
    EXPECT_EQ(std::count(run.output.begin(), run.output.end(), '\n'), 1)
        << "one-line error: " << run.output;
  }
}

TEST_F(DriversCellio, PortsListsWithoutFailing) {
  CellioRun run = cellio("ports --json");
  EXPECT_EQ(run.code, kCellioOk);
  EXPECT_EQ(run.output.front(), '[');
}

TEST_F(DriversCellio, PrinterSendAndStream) {
  CellioRun send = cellio("printer " + endpoints_ + " --start-wait-s 0.1 send M105");
  ASSERT_EQ(send.code, kCellioOk) << send.output;
  EXPECT_NE(send.output.find("ok T:"), std::string::npos);
  const flexcast::testing::ScratchDir dir;
  const std::string file = (dir / "cellio_job.gcode").string();
  std::ofstream(file) << "G28\nG1 X10 Y10 F6000 ; move\nG1 X20\nM400\n";
  CellioRun stream = cellio("printer " + endpoints_ + " --start-wait-s 0.1 stream " + file);
  ASSERT_EQ(stream.code, kCellioOk) << stream.output;
  EXPECT_NE(stream.output.find("streamed 4/4 lines"), std::string::npos) << stream.output;
  EXPECT_NE(stream.output.find("resend requests 0"), std::string::npos);
}

TEST_F(DriversCellio, ASecondProcessOnAPortInUseIsRefusedWithTheHoldersPid) {
  boost::asio::io_context io;
  SerialLink holder(io);
  ASSERT_FALSE(holder.open({sim_->printer_link, 115200})) << holder.error_text();
  CellioRun second = cellio("printer " + endpoints_ + " --start-wait-s 0.1 send M105");
  EXPECT_EQ(second.code, kCellioUnreachable) << second.output;
  EXPECT_NE(second.output.find("in use by process " + std::to_string(getpid())), std::string::npos)
      << second.output;
  // Nothing of the refused process reached the printer.
  const auto executed = sim_->log_lines("printer_executed.gcode");
  holder.close();
  EXPECT_EQ(sim_->log_lines("printer_executed.gcode"), executed);
  CellioRun after = cellio("printer " + endpoints_ + " --start-wait-s 0.1 send M105");
  EXPECT_EQ(after.code, kCellioOk) << after.output;
}

TEST_F(DriversCellio, WrongPortAndSilentPrinterHaveTheirOwnExitCodes) {
  CellioRun missing = cellio("printer --port /dev/ttyUSB-nowhere send M105");
  EXPECT_EQ(missing.code, kCellioUnreachable);
  EXPECT_NE(missing.output.find("does not exist"), std::string::npos) << missing.output;
  int master = -1, slave = -1;
  char name[256] = {};
  ASSERT_EQ(openpty(&master, &slave, name, nullptr, nullptr), 0);
  CellioRun silent =
      cellio(std::string("printer --port ") + name + " --start-wait-s 0.1 send M105");
  EXPECT_EQ(silent.code, kCellioNoAnswer) << silent.output;
  EXPECT_NE(silent.output.find("no answer from the printer"), std::string::npos) << silent.output;
  ::close(slave);
  ::close(master);
}

TEST_F(DriversCellio, DispenserShotStatusAndRepeatedId) {
  CellioRun shot =
      cellio("dispenser " + endpoints_ + " shot --volume-ml 4 --shot-id 7 --flow-ml-s 20");
  ASSERT_EQ(shot.code, kCellioOk) << shot.output;
  EXPECT_NE(shot.output.find("shot 7: 4.000 ml"), std::string::npos) << shot.output;
  CellioRun again = cellio("dispenser " + endpoints_ + " shot --volume-ml 4 --shot-id 7");
  EXPECT_EQ(again.code, kCellioOk);
  EXPECT_NE(again.output.find("already executed"), std::string::npos);
  CellioRun status = cellio("dispenser " + endpoints_ + " status");
  EXPECT_EQ(status.code, kCellioOk);
  EXPECT_NE(status.output.find("last_shot_id: 7"), std::string::npos) << status.output;
  EXPECT_EQ(sim_->log_lines("dispenser_shots.csv").size(), 2u);  // header + one shot
}

TEST_F(DriversCellio, DispenserRefillStatusAndAUsedShotId) {
  CellioRun status = cellio("dispenser " + endpoints_ + " status");
  ASSERT_EQ(status.code, kCellioOk) << status.output;
  EXPECT_NE(status.output.find("reservoir_capacity_ml: 5000.000"), std::string::npos)
      << status.output;
  EXPECT_NE(status.output.find("warnings: none"), std::string::npos) << status.output;
  CellioRun shot =
      cellio("dispenser " + endpoints_ + " shot --volume-ml 20 --shot-id 40 --flow-ml-s 20");
  ASSERT_EQ(shot.code, kCellioOk) << shot.output;
  CellioRun refill = cellio("dispenser " + endpoints_ + " refill A --volume-ml 10");
  EXPECT_EQ(refill.code, kCellioOk) << refill.output;
  EXPECT_NE(refill.output.find("reservoir A: "), std::string::npos) << refill.output;
  EXPECT_NE(refill.output.find(" of 5000.0 ml"), std::string::npos) << refill.output;
  CellioRun overflow = cellio("dispenser " + endpoints_ + " refill B --volume-ml 20");
  EXPECT_EQ(overflow.code, kCellioDeviceFailed) << overflow.output;  // only 10 mL fit
  EXPECT_NE(overflow.output.find("refused"), std::string::npos) << overflow.output;
  EXPECT_EQ(cellio("dispenser " + endpoints_ + " refill C --volume-ml 1").code, kCellioUsage);
  EXPECT_EQ(cellio("dispenser " + endpoints_ + " refill A").code, kCellioUsage);
  CellioRun used = cellio("dispenser " + endpoints_ + " shot --volume-ml 1 --shot-id 2");
  EXPECT_EQ(used.code, kCellioDeviceFailed) << used.output;
  EXPECT_NE(used.output.find("last shot id is 40"), std::string::npos) << used.output;
}

// dispenser.reservoir_a_ml / _b_ml (sim/README.md) through cellio: a shot the reservoir cannot
// feed is refused before it starts, exit 4, and the message names the part, its level and the need.
TEST_F(DriversCellio, AShotALowReservoirCannotFeedExitsFourNamingThePart) {
  for (const char* part : {"A", "B"}) {
    SCOPED_TRACE(part);
    start_sim(
        {"--faults", std::string("dispenser.reservoir_") + (part[0] == 'A' ? "a" : "b") + "_ml=5"});
    CellioRun shot =
        cellio("dispenser " + endpoints_ + " shot --volume-ml 20 --shot-id 1 --flow-ml-s 20");
    EXPECT_EQ(shot.code, kCellioDeviceFailed) << shot.output;
    EXPECT_NE(
        shot.output.find(std::string("not enough part ") + part + ": 5.0 ml in the reservoir"),
        std::string::npos)
        << shot.output;
    EXPECT_NE(shot.output.find("needs 10.0 ml"), std::string::npos) << shot.output;
    EXPECT_EQ(sim_->log_lines("dispenser_shots.csv").size(), 1u) << "nothing may be poured";
    CellioRun status = cellio("dispenser " + endpoints_ + " status");
    EXPECT_EQ(status.code, kCellioOk) << status.output;
    EXPECT_NE(
        status.output.find(std::string("reservoir_") + (part[0] == 'A' ? "a" : "b") + "_ml: 5.000"),
        std::string::npos)
        << status.output;
  }
}

TEST_F(DriversCellio, DeadOrWrongModbusDevices) {
  CellioRun dead = cellio("dispenser --modbus tcp:127.0.0.1:1 status");
  EXPECT_EQ(dead.code, kCellioUnreachable);
  EXPECT_NE(dead.output.find("cannot connect to dispenser"), std::string::npos);
  CellioRun wrong = cellio("dispenser --modbus tcp:127.0.0.1:" + std::to_string(sim_->tilt_port) +
                           " --slave 2 status");
  EXPECT_EQ(wrong.code, kCellioNoAnswer);
  EXPECT_NE(wrong.output.find("is not a FlexCast dispenser"), std::string::npos);
}

TEST_F(DriversCellio, TiltRefusesMoveBeforeHomeThenMovesAndRocks) {
  cellio("tilt " + endpoints_ + " clear");
  CellioRun refused = cellio("tilt " + endpoints_ + " move 10");
  EXPECT_EQ(refused.code, kCellioDeviceFailed) << refused.output;
  EXPECT_NE(refused.output.find("not homed"), std::string::npos);
  EXPECT_EQ(cellio("tilt " + endpoints_ + " home").code, kCellioOk);
  CellioRun move = cellio("tilt " + endpoints_ + " move 10");
  EXPECT_EQ(move.code, kCellioOk);
  EXPECT_NE(move.output.find("angle_deg: 10.00"), std::string::npos) << move.output;
  CellioRun rock = cellio("tilt " + endpoints_ + " rock 5 1 3");
  EXPECT_EQ(rock.code, kCellioOk);
  EXPECT_NE(rock.output.find("rock_cycles_done: 3"), std::string::npos) << rock.output;
}

TEST_F(DriversCellio, EstopOfBothDevicesOnTheSharedRtuLineUsesOneBus) {
  const std::string line = "rtu:" + sim_->modbus_rtu_link;
  CellioRun run = cellio("estop --dispenser " + line + " --tilt " + line + " --timeout-s 0.3");
  EXPECT_EQ(run.code, kCellioOk) << run.output;
  EXPECT_NE(run.output.find("dispenser: stopped"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("tilt: stopped"), std::string::npos) << run.output;
}

TEST_F(DriversCellio, EstopReachesEveryDevice) {
  CellioRun run = cellio("estop " + endpoints_ + " --start-wait-s 0.1");
  EXPECT_EQ(run.code, kCellioOk) << run.output;
  EXPECT_NE(run.output.find("printer: stopped"), std::string::npos);
  EXPECT_NE(run.output.find("dispenser: stopped"), std::string::npos);
  EXPECT_NE(run.output.find("tilt: stopped"), std::string::npos);
  CellioRun none = cellio("estop");
  EXPECT_EQ(none.code, kCellioUsage);
}

}  // namespace
}  // namespace flexcast::drivers
