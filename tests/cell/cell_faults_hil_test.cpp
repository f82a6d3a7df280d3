// Faults during a batch, end to end against cellsim: low resin, a dispenser alarm, a printer
// thermal runaway, a lost link and an emergency stop each put the batch in the right state, and
// the batch (or the next one) recovers with the totals still right.
#include <gtest/gtest.h>

#include <cerrno>
#include <cstring>

#include "tests/cell/helpers/cell_fixture.h"
#include "tests/cell/helpers/journal_check.h"
#include "tests/cell/helpers/pty_relay.h"
#include "tests/cell/helpers/restartable_sim.h"

namespace flexcast::cell {
namespace {

using namespace std::chrono_literals;
using testing::CellUnderTest;
using testing::RestartableSim;

class CellFaultsHil : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::write_job(dir_.path / "job");
    std::filesystem::create_directories(dir_.path / "state");
  }
  void start_cell(const std::string& faults,
                  const std::function<void(CellConfig&)>& adjust = nullptr) {
    ASSERT_TRUE(sim_.start(faults));
    config_ = sim_.config(dir_.path / "state");
    if (adjust) adjust(config_);
    cell_ = std::make_unique<CellUnderTest>(config_, AutoOperator{20, 0});
    ASSERT_TRUE(testing::run_until(
        cell_->io, [&] { return cell_->controller->ready(); }, 10s));
  }
  void submit_and_start(int replicas, int molds) {
    const ApiOutcome submitted = cell_->controller->submit(
        {{"job_dir", (dir_.path / "job").string()}, {"replicas", replicas}, {"molds", molds}});
    ASSERT_EQ(submitted.http_status, 202) << submitted.error;
    ASSERT_EQ(cell_->command("start"), 202);
  }
  nlohmann::json batch() const { return cell_->controller->status()["batch"]; }
  std::string reason() const { return cell_->controller->status().value("reason", ""); }
  bool open_prompt(const std::string& kind, std::string* id = nullptr) const {
    for (const nlohmann::json& p : cell_->controller->prompts()) {
      if (p["kind"] == kind) {
        if (id) *id = p["id"].get<std::string>();
        return true;
      }
    }
    return false;
  }
  void expect_complete(int good) {
    ASSERT_TRUE(cell_->wait_state("Complete", 90s)) << cell_->controller->status().dump(2);
    EXPECT_EQ(batch()["good"], good);
    testing::expect_shots_match(sim_.logs(), config_.journal_path(), 20.0);
  }

  testing::TempDir dir_;
  RestartableSim sim_{dir_.path / "sim"};
  CellConfig config_;
  std::unique_ptr<CellUnderTest> cell_;
};

TEST_F(CellFaultsHil, LowResinSuspendsWithARefillPromptAndRecoversAfterTheRefill) {
  // 90 mL of A: after five 20 mL shots (13.3 mL of A each) less than a shot plus the reserve.
  start_cell("dispenser.reservoir_a_ml=90");
  submit_and_start(8, 4);
  ASSERT_TRUE(cell_->wait_state("Suspended", 60s)) << cell_->controller->status().dump(2);
  std::string refill;
  EXPECT_TRUE(open_prompt("refill", &refill)) << cell_->controller->prompts().dump(2);
  EXPECT_NE(reason().find("resin low"), std::string::npos) << reason();
  EXPECT_EQ(batch()["shots"], 5);
  // Unhold without refilling changes nothing.
  ASSERT_EQ(cell_->command("unhold"), 202);
  ASSERT_TRUE(testing::run_until(
      cell_->io, [&] { return reason().find("unhold failed") != std::string::npos; }, 10s));
  EXPECT_EQ(cell_->state(), "Suspended");
  EXPECT_EQ(cell_->controller->confirm(refill, "confirm").http_status, 200);
  ASSERT_TRUE(testing::run_until(
      cell_->io, [&] { return cell_->devices.dispenser().read().reservoir_a_ml > 1000; }, 10s));
  ASSERT_EQ(cell_->command("unhold"), 202);
  expect_complete(8);
}

TEST_F(CellFaultsHil, DispenserAlarmScrapsTheShortShotAndRecoversOnUnhold) {
  start_cell("dispenser.stall_at_shot=3");
  submit_and_start(6, 4);
  ASSERT_TRUE(cell_->wait_state("Suspended", 60s)) << cell_->controller->status().dump(2);
  EXPECT_TRUE(open_prompt("fault"));
  EXPECT_EQ(batch()["scrapped"], 1);
  const auto shots = testing::journal_shots(config_.journal_path());
  ASSERT_TRUE(shots.count(3));
  EXPECT_EQ(shots.at(3).state, "short");
  EXPECT_LT(shots.at(3).dispensed_ml, 19.0);
  ASSERT_EQ(cell_->command("unhold"), 202);
  expect_complete(6);
  EXPECT_EQ(batch()["scrapped"], 1);
}

TEST_F(CellFaultsHil, PrinterThermalRunawaySuspendsAndTheSupportIsPrintedAgain) {
  start_cell("printer.thermal_runaway_at_s=450");
  submit_and_start(4, 4);
  ASSERT_TRUE(cell_->wait_state("Suspended", 60s)) << cell_->controller->status().dump(2);
  EXPECT_NE(reason().find("printer"), std::string::npos) << reason();
  const int printed_before = batch()["supports_ready"].get<int>();
  EXPECT_LT(printed_before, 4);
  // The halted printer needs a power cycle: cellsim restarts on the same ports and logs.
  sim_.kill_now();
  ASSERT_TRUE(sim_.start(""));
  ASSERT_EQ(cell_->command("unhold"), 202);
  ASSERT_TRUE(testing::run_until(
      cell_->io, [&] { return cell_->state() == "Execute"; }, 30s))
      << cell_->controller->status().dump(2);
  expect_complete(4);
  EXPECT_EQ(testing::complete_prints(sim_.logs()), 4);
}

TEST_F(CellFaultsHil, LostLinksSuspendAndReconnectOnUnhold) {
  start_cell("");
  submit_and_start(8, 4);
  ASSERT_TRUE(testing::run_until(
      cell_->io, [&] { return batch()["shots"].get<int>() >= 2; }, 60s));
  sim_.kill_now();
  ASSERT_TRUE(cell_->wait_state("Suspended", 20s)) << cell_->controller->status().dump(2);
  EXPECT_NE(reason().find("lost"), std::string::npos) << reason();
  ASSERT_TRUE(sim_.start(""));
  ASSERT_EQ(cell_->command("unhold"), 202);
  ASSERT_TRUE(testing::run_until(
      cell_->io, [&] { return cell_->state() == "Execute"; }, 30s))
      << cell_->controller->status().dump(2);
  expect_complete(8);
}

// The printer's cable alone is pulled while a support prints: the batch suspends (the dispenser
// and the table stay online), unhold cannot go on while a support is still to print and the
// printer is gone, and once it is plugged in again unhold reconnects and the support is printed
// again from the start.
TEST_F(CellFaultsHil, ALostPrinterLinkAloneSuspendsAndUnholdReconnects) {
  testing::TestRecipe recipe;
  recipe.support_moves = 300;  // a print long enough to be cut in the middle
  testing::write_job(dir_.path / "job", recipe);
  testing::PtyRelay cable;
  const std::string plug = (dir_.path / "printer-cable.tty").string();
  start_cell("", [&](CellConfig& c) {
    ASSERT_TRUE(cable.start(c.printer.port, plug)) << std::strerror(errno);
    c.printer.port = plug;
  });
  submit_and_start(4, 2);
  ASSERT_TRUE(testing::run_until(
      cell_->io,
      [&] {
        return batch()["supports_ready"].get<int>() >= 1 &&
               cell_->devices.printer().read().state == drivers::PrinterState::kPrinting;
      },
      60s))
      << cell_->controller->status().dump(2);
  cable.cut();
  ASSERT_TRUE(cell_->wait_state("Suspended", 20s)) << cell_->controller->status().dump(2);
  EXPECT_NE(reason().find("printer"), std::string::npos) << reason();
  EXPECT_NE(reason().find("unplugged"), std::string::npos) << reason();
  EXPECT_TRUE(open_prompt("fault"));
  const nlohmann::json devices = cell_->controller->devices();
  EXPECT_NE(devices["dispenser"]["state"], "offline") << devices.dump(2);
  EXPECT_NE(devices["tilt"]["state"], "offline") << devices.dump(2);
  // Unplugged, with a support still to print: unhold says so and the batch stays Suspended.
  ASSERT_EQ(cell_->command("unhold"), 202);
  ASSERT_TRUE(testing::run_until(
      cell_->io, [&] { return reason().find("unhold failed") != std::string::npos; }, 20s))
      << cell_->controller->status().dump(2);
  EXPECT_EQ(cell_->state(), "Suspended");
  ASSERT_TRUE(cable.restore());
  ASSERT_EQ(cell_->command("unhold"), 202);
  ASSERT_TRUE(testing::run_until(
      cell_->io, [&] { return cell_->state() == "Execute"; }, 30s))
      << cell_->controller->status().dump(2);
  expect_complete(4);
  EXPECT_EQ(testing::complete_prints(sim_.logs()), 2);  // one whole print per mold
  EXPECT_GE(testing::started_prints(sim_.logs()), 2);   // (3 when the cut fell mid-print)
}

TEST_F(CellFaultsHil, EmergencyStopAbortsScrapsPouredMoldsAndTheNextBatchReusesTheSupports) {
  start_cell("");
  submit_and_start(8, 4);
  ASSERT_TRUE(testing::run_until(
      cell_->io, [&] { return batch()["shots"].get<int>() >= 2 && batch()["supports_ready"] == 4; },
      60s));
  ASSERT_EQ(cell_->command("estop"), 202);
  ASSERT_TRUE(cell_->wait_state("Aborted", 20s)) << cell_->controller->status().dump(2);
  EXPECT_EQ(batch()["in_progress"], 0);
  EXPECT_GE(batch()["scrapped"].get<int>(), 2);
  EXPECT_EQ(cell_->command("unhold"), 409);
  ASSERT_EQ(cell_->command("reset"), 202);
  ASSERT_TRUE(testing::run_until(
      cell_->io, [&] { return cell_->controller->batch() == nullptr; }, 20s));
  // The printer is halted by M112, and is not needed: the four supports are in the inventory.
  submit_and_start(4, 4);
  EXPECT_EQ(batch()["supports_ready"], 4);
  expect_complete(4);
  EXPECT_EQ(testing::started_prints(sim_.logs()), 4);
}

TEST_F(CellFaultsHil, HoldFreezesTheBatchUnholdContinuesStopEndsItAndResetCloses) {
  start_cell("");
  submit_and_start(12, 4);
  ASSERT_TRUE(testing::run_until(
      cell_->io, [&] { return batch()["shots"].get<int>() >= 1; }, 60s));
  ASSERT_EQ(cell_->command("hold"), 202);
  ASSERT_TRUE(cell_->wait_state("Held", 20s)) << cell_->controller->status().dump(2);
  const int shots_held = batch()["shots"].get<int>();
  const std::size_t rows_held = sim_.logs().log_lines("dispenser_shots.csv").size();
  testing::run_until(
      cell_->io, [] { return false; }, 1500ms);  // 450 s of cell time
  EXPECT_EQ(batch()["shots"], shots_held);
  EXPECT_EQ(sim_.logs().log_lines("dispenser_shots.csv").size(), rows_held);
  EXPECT_EQ(cell_->command("hold"), 409);
  EXPECT_EQ(cell_->command("start"), 409);
  ASSERT_EQ(cell_->command("unhold"), 202);
  ASSERT_TRUE(testing::run_until(
      cell_->io, [&] { return batch()["shots"].get<int>() > shots_held; }, 30s));
  ASSERT_EQ(cell_->command("stop"), 202);
  ASSERT_TRUE(cell_->wait_state("Stopped", 30s)) << cell_->controller->status().dump(2);
  EXPECT_LT(batch()["good"].get<int>(), 12);
  testing::expect_shots_match(sim_.logs(), config_.journal_path(), 20.0);
  ASSERT_EQ(cell_->command("reset"), 202);
  ASSERT_TRUE(testing::run_until(
      cell_->io, [&] { return cell_->controller->batch() == nullptr; }, 20s));
  EXPECT_EQ(cell_->state(), "Idle");
  EXPECT_EQ(cell_->command("start"), 409);  // no batch
}

}  // namespace
}  // namespace flexcast::cell
