// The cell clock across restarts: the timeline resumes where the journal's mark left it, the
// downtime at the scale then in force, never backwards, and then runs at the new scale.
#include "cell/controller/cell_clock.h"

#include <gtest/gtest.h>

#include <thread>

namespace flexcast::cell {
namespace {

TEST(CellClock, ResumesFromTheMarkWithTheDowntimeAtTheOldScale) {
  const ClockMark mark{1000.0, 5000.0, 300.0};
  EXPECT_DOUBLE_EQ(resume_cell_s(mark, 1000.0), 5000.0);
  EXPECT_DOUBLE_EQ(resume_cell_s(mark, 1002.0), 5600.0);  // 2 wall s down at 300
}

TEST(CellClock, NeverRunsBackwardsWhenTheSystemClockWasSetBack) {
  const ClockMark mark{1000.0, 5000.0, 300.0};
  EXPECT_DOUBLE_EQ(resume_cell_s(mark, 400.0), 5000.0);
}

TEST(CellClock, RunsFromItsStartAtItsScale) {
  const CellClock clock(5000.0, 60.0);
  const double first = clock.now_s();
  EXPECT_GE(first, 5000.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const double later = clock.now_s();
  EXPECT_GE(later - first, 60.0 * 0.019);  // at least 20 ms of wall time went by
  const ClockMark mark = clock.mark();
  EXPECT_DOUBLE_EQ(mark.time_scale, 60.0);
  EXPECT_GE(mark.cell_s, later);
  // A deadline 60 cell s ahead is about 1 wall s away at scale 60.
  const double wall_s =
      std::chrono::duration<double>(clock.wall_until(clock.now_s() + 60.0)).count();
  EXPECT_GT(wall_s, 0.5);
  EXPECT_LE(wall_s, 1.0);
}

}  // namespace
}  // namespace flexcast::cell
