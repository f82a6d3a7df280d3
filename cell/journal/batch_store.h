#pragma once
// The journal's schema and the rows of the batch model (batch/batch_model.h): each save_*()
// returns a unit of work for Journal::write(), and load_cell() rebuilds the live batch after a
// restart. Rows are upserted whole, so writing the same state twice is harmless.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "cell/batch/batch_model.h"
#include "cell/controller/cell_clock.h"
#include "cell/journal/journal.h"

namespace flexcast::cell {

/// The journal's tables (applied by Journal::open()).
const std::string& journal_schema();

/// Upserts the batch row (state, counts, the job as JSON).
Journal::Work save_batch(const Batch& batch);
/// Upserts a tray row.
Journal::Work save_tray(std::int64_t batch_id, const Tray& tray);
/// Upserts a mold row.
Journal::Work save_mold(std::int64_t batch_id, const Mold& mold);
/// Upserts a replica row.
Journal::Work save_replica(std::int64_t batch_id, const Replica& replica);
/// Upserts a shot row.
Journal::Work save_shot(std::int64_t batch_id, const Shot& shot);
/// Upserts a support row (the inventory); `batch_id` 0 = free.
Journal::Work save_support(std::int64_t batch_id, const Support& support);
/// Upserts a prompt row.
Journal::Work save_prompt(std::int64_t batch_id, const Prompt& prompt);
/// Appends a device step or event to the log (kind "home", "purge", "reconcile", ...).
Journal::Work log_step(std::int64_t batch_id, const std::string& kind, const std::string& detail,
                       double time_s);
/// Runs several units of work in one transaction, in order.
Journal::Work all_of(std::vector<Journal::Work> works);

/// What the journal holds at start-up.
struct LoadedCell {
  std::optional<Batch> batch;               ///< the open batch (not yet reset), if any
  std::vector<Support> supports;            ///< the inventory (every support ever printed)
  std::vector<std::int64_t> support_batch;  ///< the batch holding each support (0 = free)
  std::uint32_t max_shot_id = 0;            ///< highest shot id ever journalled
  std::int64_t max_replica_id = 0;          ///< highest replica id
  std::int64_t max_prompt_id = 0;           ///< highest prompt id
  std::int64_t max_support_id = 0;          ///< highest support id
  std::int64_t max_batch_id = 0;            ///< highest batch id
  double epoch_unix_s = 0;  ///< the origin a journal from before clock marks kept (0 = none)
  ClockMark clock_mark;     ///< where the cell's timeline was last (time_scale 0 = no mark)
  bool bed_dirty = false;   ///< a print started since the printer's bed was last cleared
};

/// Reads the open batch, the inventory and the id high-water marks.
void load_cell(Db& db, LoadedCell& out);
/// Stores the cell clock's mark (with every write: where a restarted celld resumes).
Journal::Work save_clock_mark(const ClockMark& mark);
/// Stores whether a print is on the printer's bed (set when one starts, cleared by the operator).
Journal::Work save_bed_dirty(bool dirty);
/// Marks a batch closed (after reset), freeing its supports for the inventory.
Journal::Work close_batch(std::int64_t batch_id);

}  // namespace flexcast::cell
