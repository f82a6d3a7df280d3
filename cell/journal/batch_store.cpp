#include "cell/journal/batch_store.h"

#include <cstdio>
#include <cstdlib>
#include <map>

#include <nlohmann/json.hpp>

namespace flexcast::cell {
namespace {

nlohmann::json job_json(const Job& job) {
  const CastingRecipe& r = job.recipe;
  return {{"dir", job.dir},
          {"support_gcode", job.support_gcode},
          {"support_hash", job.support_hash},
          {"support_print_s", job.support_print_s},
          {"recipe",
           {{"shot_volume_ml", r.shot_volume_ml},
            {"ratio_a", r.ratio_a},
            {"ratio_b", r.ratio_b},
            {"flow_ml_s", r.flow_ml_s},
            {"pot_life_s", r.pot_life_s},
            {"demold_s", r.demold_s},
            {"resin_name", r.resin_name},
            {"tilt",
             {{"amplitude_deg", r.tilt.amplitude_deg},
              {"period_s", r.tilt.period_s},
              {"start_s", r.tilt.start_s},
              {"duration_s", r.tilt.duration_s}}}}}};
}

Job job_from_json(const nlohmann::json& j) {
  Job job;
  job.dir = j.value("dir", "");
  job.support_gcode = j.value("support_gcode", "");
  job.support_hash = j.value("support_hash", "");
  job.support_print_s = j.value("support_print_s", 0.0);
  const nlohmann::json& r = j.at("recipe");
  job.recipe.shot_volume_ml = r.value("shot_volume_ml", 0.0);
  job.recipe.ratio_a = r.value("ratio_a", 1.0);
  job.recipe.ratio_b = r.value("ratio_b", 1.0);
  job.recipe.flow_ml_s = r.value("flow_ml_s", 10.0);
  job.recipe.pot_life_s = r.value("pot_life_s", 600.0);
  job.recipe.demold_s = r.value("demold_s", 1800.0);
  job.recipe.resin_name = r.value("resin_name", "");
  const nlohmann::json& t = r.at("tilt");
  job.recipe.tilt.amplitude_deg = t.value("amplitude_deg", 5.0);
  job.recipe.tilt.period_s = t.value("period_s", 2.0);
  job.recipe.tilt.start_s = t.value("start_s", 0.0);
  job.recipe.tilt.duration_s = t.value("duration_s", 60.0);
  return job;
}

const std::string kSchema = R"sql(
CREATE TABLE IF NOT EXISTS meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS batches(
  id INTEGER PRIMARY KEY, job TEXT NOT NULL, target INTEGER NOT NULL, molds INTEGER NOT NULL,
  state TEXT NOT NULL, hold_reason TEXT NOT NULL DEFAULT '', created_s REAL NOT NULL,
  started_s REAL NOT NULL, finished_s REAL NOT NULL, closed INTEGER NOT NULL DEFAULT 0);
CREATE TABLE IF NOT EXISTS molds(
  batch_id INTEGER NOT NULL, slot INTEGER NOT NULL, support_id INTEGER NOT NULL,
  casts INTEGER NOT NULL, generation INTEGER NOT NULL, PRIMARY KEY(batch_id, slot));
CREATE TABLE IF NOT EXISTS trays(
  batch_id INTEGER NOT NULL, idx INTEGER NOT NULL, slots TEXT NOT NULL, phase TEXT NOT NULL,
  cycle INTEGER NOT NULL, replicas TEXT NOT NULL, first_pour_s REAL NOT NULL,
  last_pour_s REAL NOT NULL, rock_started INTEGER NOT NULL, rock_counter_before INTEGER NOT NULL,
  cycle_slots TEXT NOT NULL, PRIMARY KEY(batch_id, idx));
CREATE TABLE IF NOT EXISTS replicas(
  id INTEGER PRIMARY KEY, batch_id INTEGER NOT NULL, slot INTEGER NOT NULL, tray INTEGER NOT NULL,
  cycle INTEGER NOT NULL, shot_id INTEGER NOT NULL, state TEXT NOT NULL, poured_s REAL NOT NULL,
  note TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS shots(
  id INTEGER PRIMARY KEY, batch_id INTEGER NOT NULL, replica_id INTEGER NOT NULL,
  volume_ml REAL NOT NULL, state TEXT NOT NULL, dispensed_ml REAL NOT NULL,
  started_s REAL NOT NULL, finished_s REAL NOT NULL);
CREATE TABLE IF NOT EXISTS supports(
  id INTEGER PRIMARY KEY, gcode_hash TEXT NOT NULL, state TEXT NOT NULL, slot INTEGER NOT NULL,
  batch_id INTEGER NOT NULL);
CREATE TABLE IF NOT EXISTS prompts(
  id INTEGER PRIMARY KEY, batch_id INTEGER NOT NULL, kind TEXT NOT NULL, text TEXT NOT NULL,
  molds TEXT NOT NULL, buttons TEXT NOT NULL, tray INTEGER NOT NULL, replica_id INTEGER NOT NULL,
  open INTEGER NOT NULL, answer TEXT NOT NULL, created_s REAL NOT NULL, answered_s REAL NOT NULL);
CREATE TABLE IF NOT EXISTS steps(
  id INTEGER PRIMARY KEY, batch_id INTEGER NOT NULL, kind TEXT NOT NULL, detail TEXT NOT NULL,
  time_s REAL NOT NULL);
)sql";

std::int64_t max_id(Db& db, const char* table) {
  Statement s = db.prepare(std::string("SELECT COALESCE(MAX(id), 0) FROM ") + table);
  std::int64_t id = 0;
  while (s.step()) id = s.integer(0);
  return id;
}

// The rows of a batch's children, in the column order of the row readers below.
constexpr const char* kMoldsOfBatch =
    "SELECT slot, support_id, casts, generation FROM molds WHERE batch_id=? ORDER BY slot";
constexpr const char* kTraysOfBatch =
    "SELECT idx, slots, phase, cycle, replicas, first_pour_s, last_pour_s, rock_started, "
    "rock_counter_before, cycle_slots FROM trays WHERE batch_id=? ORDER BY idx";
constexpr const char* kReplicasOfBatch =
    "SELECT id, slot, tray, cycle, shot_id, state, poured_s, note FROM replicas WHERE "
    "batch_id=?";
constexpr const char* kShotsOfBatch =
    "SELECT id, replica_id, volume_ml, state, dispensed_ml, started_s, finished_s FROM shots "
    "WHERE batch_id=?";
constexpr const char* kPromptsOfBatch =
    "SELECT id, kind, text, molds, buttons, tray, replica_id, open, answer, created_s, "
    "answered_s FROM prompts WHERE batch_id=?";

// Runs `sql`, whose one parameter is the batch id, and passes each row to `take`.
template <class Take>
void for_each_row(Db& db, const char* sql, std::int64_t batch_id, Take take) {
  Statement rows = db.prepare(sql);
  rows.bind(1, batch_id);
  while (rows.step()) take(static_cast<const Statement&>(rows));
}

// Stores each row read by `from` in `by_id` under its id.
template <class Id, class Row>
auto keyed_by_id(std::map<Id, Row>& by_id, Row (*from)(const Statement&)) {
  return [&by_id, from](const Statement& row) {
    Row r = from(row);
    by_id[r.id] = r;
  };
}

Mold mold_from(const Statement& row) {  // kMoldsOfBatch
  return {static_cast<int>(row.integer(0)), row.integer(1), static_cast<int>(row.integer(2)),
          static_cast<int>(row.integer(3))};
}

Tray tray_from(const Statement& row) {  // kTraysOfBatch
  Tray t;
  t.index = static_cast<int>(row.integer(0));
  t.slots = nlohmann::json::parse(row.text(1)).get<std::vector<int>>();
  t.phase = parse_tray_phase(row.text(2)).value_or(TrayPhase::kSupports);
  t.cycle = static_cast<int>(row.integer(3));
  t.replicas = nlohmann::json::parse(row.text(4)).get<std::vector<std::int64_t>>();
  t.first_pour_s = row.real(5);
  t.last_pour_s = row.real(6);
  t.rock_started = row.integer(7) != 0;
  t.rock_counter_before = static_cast<std::uint32_t>(row.integer(8));
  t.cycle_slots = nlohmann::json::parse(row.text(9)).get<std::vector<int>>();
  return t;
}

Replica replica_from(const Statement& row) {  // kReplicasOfBatch
  Replica r;
  r.id = row.integer(0);
  r.slot = static_cast<int>(row.integer(1));
  r.tray = static_cast<int>(row.integer(2));
  r.cycle = static_cast<int>(row.integer(3));
  r.shot_id = static_cast<std::uint32_t>(row.integer(4));
  r.state = parse_replica_state(row.text(5)).value_or(ReplicaState::kScrapped);
  r.poured_s = row.real(6);
  r.note = row.text(7);
  return r;
}

Shot shot_from(const Statement& row) {  // kShotsOfBatch
  Shot s;
  s.id = static_cast<std::uint32_t>(row.integer(0));
  s.replica_id = row.integer(1);
  s.volume_ml = row.real(2);
  s.state = parse_shot_state(row.text(3)).value_or(ShotState::kJournalled);
  s.dispensed_ml = row.real(4);
  s.started_s = row.real(5);
  s.finished_s = row.real(6);
  return s;
}

Prompt prompt_from(const Statement& row) {  // kPromptsOfBatch
  Prompt p;
  p.id = row.integer(0);
  p.kind = parse_prompt_kind(row.text(1)).value_or(PromptKind::kFault);
  p.text = row.text(2);
  p.molds = nlohmann::json::parse(row.text(3)).get<std::vector<int>>();
  p.buttons = nlohmann::json::parse(row.text(4)).get<std::vector<std::string>>();
  p.tray = static_cast<int>(row.integer(5));
  p.replica_id = row.integer(6);
  p.open = row.integer(7) != 0;
  p.answer = row.text(8);
  p.created_s = row.real(9);
  p.answered_s = row.real(10);
  return p;
}

void load_children(Db& db, Batch& b) {
  for_each_row(db, kMoldsOfBatch, b.id,
               [&](const Statement& row) { b.molds.push_back(mold_from(row)); });
  for_each_row(db, kTraysOfBatch, b.id,
               [&](const Statement& row) { b.trays.push_back(tray_from(row)); });
  for_each_row(db, kReplicasOfBatch, b.id, keyed_by_id(b.replicas, replica_from));
  for_each_row(db, kShotsOfBatch, b.id, keyed_by_id(b.shots, shot_from));
  for_each_row(db, kPromptsOfBatch, b.id, keyed_by_id(b.prompts, prompt_from));
}

}  // namespace

const std::string& journal_schema() {
  return kSchema;
}

Journal::Work save_batch(const Batch& batch) {
  return [b = batch](Db& db) {
    db.prepare(
          "INSERT INTO batches(id, job, target, molds, state, hold_reason, created_s, started_s, "
          "finished_s) VALUES(?,?,?,?,?,?,?,?,?) ON CONFLICT(id) DO UPDATE SET "
          "state=excluded.state, hold_reason=excluded.hold_reason, started_s=excluded.started_s, "
          "finished_s=excluded.finished_s")
        .bind_all(b.id, job_json(b.job).dump(), b.target, b.mold_count, to_string(b.state),
                  b.hold_reason, b.created_s, b.started_s, b.finished_s)
        .run();
  };
}

Journal::Work save_tray(std::int64_t batch_id, const Tray& tray) {
  return [batch_id, t = tray](Db& db) {
    db.prepare("INSERT OR REPLACE INTO trays VALUES(?,?,?,?,?,?,?,?,?,?,?)")
        .bind_all(batch_id, t.index, nlohmann::json(t.slots).dump(), to_string(t.phase), t.cycle,
                  nlohmann::json(t.replicas).dump(), t.first_pour_s, t.last_pour_s,
                  t.rock_started ? 1 : 0, t.rock_counter_before,
                  nlohmann::json(t.cycle_slots).dump())
        .run();
  };
}

Journal::Work save_mold(std::int64_t batch_id, const Mold& mold) {
  return [batch_id, m = mold](Db& db) {
    db.prepare("INSERT OR REPLACE INTO molds VALUES(?,?,?,?,?)")
        .bind_all(batch_id, m.slot, m.support_id, m.casts, m.generation)
        .run();
  };
}

Journal::Work save_replica(std::int64_t batch_id, const Replica& replica) {
  return [batch_id, r = replica](Db& db) {
    db.prepare("INSERT OR REPLACE INTO replicas VALUES(?,?,?,?,?,?,?,?,?)")
        .bind_all(r.id, batch_id, r.slot, r.tray, r.cycle, r.shot_id, to_string(r.state),
                  r.poured_s, r.note)
        .run();
  };
}

Journal::Work save_shot(std::int64_t batch_id, const Shot& shot) {
  return [batch_id, s = shot](Db& db) {
    db.prepare("INSERT OR REPLACE INTO shots VALUES(?,?,?,?,?,?,?,?)")
        .bind_all(s.id, batch_id, s.replica_id, s.volume_ml, to_string(s.state), s.dispensed_ml,
                  s.started_s, s.finished_s)
        .run();
  };
}

Journal::Work save_support(std::int64_t batch_id, const Support& support) {
  return [batch_id, s = support](Db& db) {
    db.prepare("INSERT OR REPLACE INTO supports VALUES(?,?,?,?,?)")
        .bind_all(s.id, s.gcode_hash, to_string(s.state), s.slot, batch_id)
        .run();
  };
}

Journal::Work save_prompt(std::int64_t batch_id, const Prompt& prompt) {
  return [batch_id, p = prompt](Db& db) {
    db.prepare("INSERT OR REPLACE INTO prompts VALUES(?,?,?,?,?,?,?,?,?,?,?,?)")
        .bind_all(p.id, batch_id, to_string(p.kind), p.text, nlohmann::json(p.molds).dump(),
                  nlohmann::json(p.buttons).dump(), p.tray, p.replica_id, p.open ? 1 : 0, p.answer,
                  p.created_s, p.answered_s)
        .run();
  };
}

Journal::Work log_step(std::int64_t batch_id, const std::string& kind, const std::string& detail,
                       double time_s) {
  return [=](Db& db) {
    db.prepare("INSERT INTO steps(batch_id, kind, detail, time_s) VALUES(?,?,?,?)")
        .bind_all(batch_id, kind, detail, time_s)
        .run();
  };
}

Journal::Work all_of(std::vector<Journal::Work> works) {
  return [works = std::move(works)](Db& db) {
    for (const Journal::Work& w : works) w(db);
  };
}

Journal::Work save_clock_mark(const ClockMark& mark) {
  return [mark](Db& db) {
    for (const auto& [key, value] : {std::pair<const char*, double>{"clock_unix_s", mark.unix_s},
                                     {"clock_cell_s", mark.cell_s},
                                     {"clock_time_scale", mark.time_scale}}) {
      char text[32];
      std::snprintf(text, sizeof text, "%.17g", value);
      db.prepare("INSERT OR REPLACE INTO meta VALUES(?, ?)").bind(1, key).bind(2, text).run();
    }
  };
}

Journal::Work save_bed_dirty(bool dirty) {
  return [dirty](Db& db) {
    db.prepare("INSERT OR REPLACE INTO meta VALUES('bed_dirty', ?)")
        .bind(1, dirty ? "1" : "0")
        .run();
  };
}

Journal::Work close_batch(std::int64_t batch_id) {
  return [batch_id](Db& db) {
    db.prepare("UPDATE batches SET closed=1 WHERE id=?").bind(1, batch_id).run();
    db.prepare("UPDATE supports SET batch_id=0, slot=-1 WHERE batch_id=?").bind(1, batch_id).run();
  };
}

void load_cell(Db& db, LoadedCell& out) {
  Statement meta = db.prepare("SELECT key, value FROM meta");
  while (meta.step()) {
    const std::string key = meta.text(0);
    const double value = std::strtod(meta.text(1).c_str(), nullptr);  // 0 when not a number
    if (key == "epoch_unix_s") out.epoch_unix_s = value;
    if (key == "clock_unix_s") out.clock_mark.unix_s = value;
    if (key == "clock_cell_s") out.clock_mark.cell_s = value;
    if (key == "clock_time_scale") out.clock_mark.time_scale = value;
    if (key == "bed_dirty") out.bed_dirty = value != 0;
  }
  out.max_shot_id = static_cast<std::uint32_t>(max_id(db, "shots"));
  out.max_replica_id = max_id(db, "replicas");
  out.max_prompt_id = max_id(db, "prompts");
  out.max_support_id = max_id(db, "supports");
  out.max_batch_id = max_id(db, "batches");
  Statement supports = db.prepare("SELECT id, gcode_hash, state, slot, batch_id FROM supports");
  while (supports.step()) {
    Support s;
    s.id = supports.integer(0);
    s.gcode_hash = supports.text(1);
    s.state = parse_support_state(supports.text(2)).value_or(SupportState::kInterrupted);
    s.slot = static_cast<int>(supports.integer(3));
    out.supports.push_back(s);
    out.support_batch.push_back(supports.integer(4));
  }
  Statement batch = db.prepare(
      "SELECT id, job, target, molds, state, hold_reason, created_s, started_s, finished_s FROM "
      "batches WHERE closed=0 ORDER BY id DESC LIMIT 1");
  while (batch.step()) {
    Batch b;
    b.id = batch.integer(0);
    b.job = job_from_json(nlohmann::json::parse(batch.text(1)));
    b.target = static_cast<int>(batch.integer(2));
    b.mold_count = static_cast<int>(batch.integer(3));
    b.state = parse_state(batch.text(4)).value_or(PackmlState::kHeld);
    b.hold_reason = batch.text(5);
    b.created_s = batch.real(6);
    b.started_s = batch.real(7);
    b.finished_s = batch.real(8);
    out.batch = b;
  }
  if (out.batch) load_children(db, *out.batch);
}

}  // namespace flexcast::cell
