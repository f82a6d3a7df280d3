#pragma once
// What the end-to-end tests assert about a finished batch: the dispenser's own log
// (dispenser_shots.csv) and the journal agree shot for shot, no shot id ran twice, every
// complete shot is within 0.5 % of the recipe's volume, and the replica counts add up.

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <string>

#include "cell/journal/sqlite_db.h"
#include "tests/cell/helpers/cell_fixture.h"

namespace flexcast::cell::testing {

/// A shot as the journal has it.
struct JournalShot {
  std::string state;         ///< done, short, not_started, journalled
  double volume_ml = 0;      ///< requested
  double dispensed_ml = 0;   ///< reported
  std::int64_t replica = 0;  ///< the replica it filled
};

/// Every shot in the journal at `path`.
inline std::map<std::uint32_t, JournalShot> journal_shots(const std::string& path) {
  std::map<std::uint32_t, JournalShot> shots;
  Db db(path);
  Statement s = db.prepare("SELECT id, state, volume_ml, dispensed_ml, replica_id FROM shots");
  while (s.step())
    shots[static_cast<std::uint32_t>(s.integer(0))] = {s.text(1), s.real(2), s.real(3),
                                                       s.integer(4)};
  return shots;
}

/// Replica counts by state in the journal (all batches).
inline std::map<std::string, int> journal_replicas(const std::string& path) {
  std::map<std::string, int> counts;
  Db db(path);
  Statement s = db.prepare("SELECT state, COUNT(*) FROM replicas GROUP BY state");
  while (s.step()) counts[s.text(0)] = static_cast<int>(s.integer(1));
  return counts;
}

/// Details of the journal's step log entries of `kind` ("restart", "reconcile", "rock", ...).
inline std::vector<std::string> journal_steps(const std::string& path, const std::string& kind) {
  std::vector<std::string> details;
  Db db(path);
  Statement s = db.prepare("SELECT detail FROM steps WHERE kind=? ORDER BY id");
  s.bind(1, kind);
  while (s.step()) details.push_back(s.text(0));
  return details;
}

/// Checks the dispenser's log against the journal; returns the number of shots the device ran.
inline int expect_shots_match(const drivers::testing::CellsimProcess& sim,
                              const std::string& journal_path, double shot_volume_ml) {
  const auto rows = csv_rows(sim.log_lines("dispenser_shots.csv"));
  const auto shots = journal_shots(journal_path);
  std::set<std::uint32_t> seen;
  for (const auto& row : rows) {
    const std::uint32_t id = static_cast<std::uint32_t>(std::stoul(row.at(0)));
    EXPECT_TRUE(seen.insert(id).second) << "shot id " << id << " ran twice on the dispenser";
    auto it = shots.find(id);
    if (it == shots.end()) {
      ADD_FAILURE() << "shot " << id << " ran on the dispenser but is not in the journal";
      continue;
    }
    const double poured_ml = (std::stod(row.at(1)) + std::stod(row.at(2))) / 1000.0;
    if (row.at(5) == "done") {
      EXPECT_EQ(it->second.state, "done") << "shot " << id;
      EXPECT_NEAR(poured_ml, shot_volume_ml, 0.005 * shot_volume_ml) << "shot " << id;
    } else {
      EXPECT_EQ(it->second.state, "short") << "shot " << id << " ended " << row.at(5);
    }
    EXPECT_NEAR(it->second.dispensed_ml, poured_ml, 0.01 * shot_volume_ml) << "shot " << id;
  }
  for (const auto& [id, shot] : shots) {
    if (shot.state == "done" || shot.state == "short")
      EXPECT_TRUE(seen.count(id)) << "journal shot " << id << " (" << shot.state
                                  << ") never ran on the dispenser";
    else
      EXPECT_FALSE(seen.count(id))
          << "journal shot " << id << " is " << shot.state << " but ran on the dispenser";
  }
  return static_cast<int>(rows.size());
}

/// Complete support prints in printer_executed.gcode (start and end markers both seen).
inline int complete_prints(const drivers::testing::CellsimProcess& sim) {
  int complete = 0;
  bool open = false;
  for (const std::string& line : sim.log_lines("printer_executed.gcode")) {
    if (line == kSupportStart) open = true;
    if (line == kSupportEnd && open) {
      ++complete;
      open = false;
    }
  }
  return complete;
}

/// Support prints started in printer_executed.gcode.
inline int started_prints(const drivers::testing::CellsimProcess& sim) {
  int started = 0;
  for (const std::string& line : sim.log_lines("printer_executed.gcode"))
    if (line == kSupportStart) ++started;
  return started;
}

}  // namespace flexcast::cell::testing
