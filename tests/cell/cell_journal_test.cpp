// The journal: committed writes survive a reopen, a batch comes back as it was written, writes
// keep their order, a failed write is reported (and rolled back), and the io_context keeps
// running while the journal thread commits.
#include <gtest/gtest.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <filesystem>

#include "cell/journal/batch_store.h"
#include "tests/cell/helpers/cell_fixture.h"

namespace flexcast::cell {
namespace {

using namespace std::chrono_literals;

Batch sample_batch() {
  Batch b;
  b.id = 7;
  b.job.dir = "/jobs/knight";
  b.job.support_hash = "00ff00ff00ff00ff";
  b.job.recipe.shot_volume_ml = 42.5;
  b.job.recipe.pot_life_s = 420;
  b.target = 200;
  b.mold_count = 2;
  b.state = PackmlState::kExecute;
  b.molds = {{0, 11, 3, 1}, {1, 0, 0, 2}};
  Tray t;
  t.index = 0;
  t.slots = {0, 1};
  t.phase = TrayPhase::kRock;
  t.cycle = 4;
  t.cycle_slots = {0, 1};
  t.replicas = {5, 6};
  t.rock_started = true;
  t.rock_counter_before = 99;
  b.trays = {t};
  b.replicas[5] = {5, 0, 0, 4, 31, ReplicaState::kPoured, 1234.5, ""};
  b.replicas[6] = {6, 1, 0, 4, 32, ReplicaState::kPouring, 0, ""};
  b.shots[31] = {31, 5, 42.5, ShotState::kDone, 42.4, 1200, 1234.5};
  b.shots[32] = {32, 6, 42.5, ShotState::kJournalled, 0, 1235, 0};
  return b;
}

Journal::Work save_all(const Batch& b) {
  std::vector<Journal::Work> works{save_batch(b), save_tray(b.id, b.trays[0])};
  for (const Mold& m : b.molds) works.push_back(save_mold(b.id, m));
  for (const auto& [id, r] : b.replicas) works.push_back(save_replica(b.id, r));
  for (const auto& [id, s] : b.shots) works.push_back(save_shot(b.id, s));
  return all_of(std::move(works));
}

TEST(CellJournal, ABatchComesBackAsItWasWrittenAfterAReopen) {
  testing::TempDir dir;
  const std::string path = (dir.path / "journal.sqlite").string();
  const Batch written = sample_batch();
  {
    boost::asio::io_context io;
    Journal journal(io);
    ASSERT_TRUE(journal.open(path, journal_schema())) << journal.error();
    bool done = false;
    std::error_code result;
    journal.write(save_all(written), [&](std::error_code ec) {
      result = ec;
      done = true;
    });
    ASSERT_TRUE(testing::run_until(
        io, [&] { return done; }, 5s));
    EXPECT_FALSE(result);
    ASSERT_TRUE(journal.read_now(save_clock_mark({1.5e9 + 0.25, 1234.5, 60})));
  }
  boost::asio::io_context io;
  Journal journal(io);
  ASSERT_TRUE(journal.open(path, journal_schema()));
  LoadedCell loaded;
  ASSERT_TRUE(journal.read_now([&](Db& db) { load_cell(db, loaded); }));
  ASSERT_TRUE(loaded.batch);
  const Batch& b = *loaded.batch;
  EXPECT_EQ(b.id, 7);
  EXPECT_EQ(b.state, PackmlState::kExecute);
  EXPECT_EQ(b.job.dir, "/jobs/knight");
  EXPECT_DOUBLE_EQ(b.job.recipe.shot_volume_ml, 42.5);
  EXPECT_DOUBLE_EQ(b.job.recipe.pot_life_s, 420);
  ASSERT_EQ(b.molds.size(), 2u);
  EXPECT_EQ(b.molds[0].support_id, 11);
  EXPECT_EQ(b.molds[1].generation, 2);
  ASSERT_EQ(b.trays.size(), 1u);
  EXPECT_EQ(b.trays[0].phase, TrayPhase::kRock);
  EXPECT_TRUE(b.trays[0].rock_started);
  EXPECT_EQ(b.trays[0].rock_counter_before, 99u);
  EXPECT_EQ(b.trays[0].replicas, (std::vector<std::int64_t>{5, 6}));
  EXPECT_EQ(b.replicas.at(5).state, ReplicaState::kPoured);
  EXPECT_EQ(b.shots.at(32).state, ShotState::kJournalled);
  EXPECT_EQ(loaded.max_shot_id, 32u);
  EXPECT_EQ(loaded.max_replica_id, 6);
  EXPECT_DOUBLE_EQ(loaded.clock_mark.unix_s, 1.5e9 + 0.25);
  EXPECT_DOUBLE_EQ(loaded.clock_mark.cell_s, 1234.5);
  EXPECT_DOUBLE_EQ(loaded.clock_mark.time_scale, 60);
}

TEST(CellJournal, AClosedBatchIsNotReopenedAndFreesItsSupports) {
  testing::TempDir dir;
  boost::asio::io_context io;
  Journal journal(io);
  ASSERT_TRUE(journal.open((dir.path / "j.sqlite").string(), journal_schema()));
  const Batch b = sample_batch();
  Support s{11, b.job.support_hash, SupportState::kPrinted, 0};
  ASSERT_TRUE(journal.read_now(all_of({save_all(b), save_support(b.id, s), close_batch(b.id)})));
  LoadedCell loaded;
  ASSERT_TRUE(journal.read_now([&](Db& db) { load_cell(db, loaded); }));
  EXPECT_FALSE(loaded.batch);
  ASSERT_EQ(loaded.supports.size(), 1u);
  EXPECT_EQ(loaded.support_batch[0], 0);
  EXPECT_EQ(loaded.supports[0].slot, -1);
  EXPECT_EQ(loaded.supports[0].state, SupportState::kPrinted);
}

TEST(CellJournal, AFailedWriteIsReportedAndRolledBack) {
  testing::TempDir dir;
  boost::asio::io_context io;
  Journal journal(io);
  ASSERT_TRUE(journal.open((dir.path / "j.sqlite").string(), journal_schema()));
  const Batch b = sample_batch();
  std::error_code result;
  bool done = false;
  journal.write(all_of({save_batch(b), [](Db& db) { db.exec("INSERT INTO nowhere VALUES(1)"); }}),
                [&](std::error_code ec) {
                  result = ec;
                  done = true;
                });
  ASSERT_TRUE(testing::run_until(
      io, [&] { return done; }, 5s));
  EXPECT_TRUE(result);
  EXPECT_NE(journal.error().find("nowhere"), std::string::npos) << journal.error();
  LoadedCell loaded;
  ASSERT_TRUE(journal.read_now([&](Db& db) { load_cell(db, loaded); }));
  EXPECT_FALSE(loaded.batch);  // the batch row of the failed transaction is not there
  EXPECT_EQ(journal.stats().failures, 1u);
}

TEST(CellJournal, WritesCommitInOrderWhileTheIoContextKeepsRunning) {
  testing::TempDir dir;
  boost::asio::io_context io;
  Journal journal(io);
  ASSERT_TRUE(journal.open((dir.path / "j.sqlite").string(), journal_schema()));
  const int writes = 200;
  std::vector<int> completed;
  for (int i = 0; i < writes; ++i) {
    journal.write(log_step(1, "test", std::to_string(i), i), [&completed, i](std::error_code ec) {
      if (!ec) completed.push_back(i);
    });
  }
  // A 1 ms timer keeps ticking on the io_context while the fsync'ed commits run elsewhere.
  int ticks = 0;
  boost::asio::steady_timer timer(io);
  std::function<void()> tick = [&] {
    ++ticks;
    timer.expires_after(1ms);
    timer.async_wait([&](boost::system::error_code ec) {
      if (!ec) tick();
    });
  };
  tick();
  const auto start = std::chrono::steady_clock::now();
  ASSERT_TRUE(testing::run_until(
      io, [&] { return completed.size() == writes; }, 30s));
  const double elapsed_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  timer.cancel();
  for (int i = 0; i < writes; ++i) ASSERT_EQ(completed[i], i);
  // The loop ran at least a tick for every 4 ms of journal work: it was never blocked by it.
  EXPECT_GE(ticks, static_cast<int>(elapsed_ms / 4));
  EXPECT_EQ(journal.stats().writes, static_cast<std::uint64_t>(writes));
}

}  // namespace
}  // namespace flexcast::cell
