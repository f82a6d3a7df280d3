// celld --sim's launcher: a cellsim is reused only while it holds DIR/cellsim.lock, whatever
// endpoints.json says. No simulator runs here: the lock is held by the test itself (flock locks
// belong to an open file, so a second open in the same process sees it), and the "cellsim"
// started for a stale directory is /bin/false, whose exit the launcher must report.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <fstream>

#include "cell/controller/sim_launcher.h"
#include "tests/helpers/scratch_dir.h"

namespace flexcast::cell {
namespace {

// endpoints.json naming `pid`, as cellsim writes it (the launcher needs only that it exists).
void write_endpoints(const std::filesystem::path& dir, long pid) {
  std::ofstream(dir / "endpoints.json") << "{\"pid\": " << pid << ", \"printer\": {}}\n";
}

SimOptions options_for(const std::filesystem::path& dir) {
  SimOptions options;
  options.cellsim = "/bin/false";  // exits at once with status 1: nothing may need it to run
  options.state_dir = dir.string();
  options.wait_s = 5;
  return options;
}

TEST(CellSimLauncher, ReusesTheCellsimThatHoldsTheLock) {
  testing::ScratchDir dir;
  write_endpoints(dir.path(), 999999);  // a pid that is not alive: the lock decides, not the pid
  const int fd = ::open((dir / "cellsim.lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  const SimLaunch launch = start_or_reuse_cellsim(options_for(dir.path()));
  ::close(fd);
  EXPECT_EQ(launch.error, "");
  EXPECT_EQ(launch.started, -1) << "a second cellsim was started on a locked state dir";
  EXPECT_EQ(launch.endpoints, (dir / "endpoints.json").string());
  EXPECT_TRUE(std::filesystem::exists(dir / "endpoints.json"));
}

TEST(CellSimLauncher, StartsOneWhenTheLockIsFreeEvenIfThePidInEndpointsLives) {
  testing::ScratchDir dir;
  write_endpoints(dir.path(), ::getpid());             // alive, but not a cellsim holding the lock
  { std::ofstream(dir / "cellsim.lock") << "12345"; }  // left by a cellsim that ended
  const SimLaunch launch = start_or_reuse_cellsim(options_for(dir.path()));
  EXPECT_EQ(launch.started, -1);
  EXPECT_NE(launch.error.find("cellsim exited (status 1)"), std::string::npos) << launch.error;
  EXPECT_FALSE(std::filesystem::exists(dir / "endpoints.json"))
      << "the stale endpoints.json should have been removed before the start";
}

}  // namespace
}  // namespace flexcast::cell
