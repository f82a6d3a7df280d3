#pragma once
// A thin RAII layer over one SQLite connection: open, exec, prepared statements with bound
// values. Failures throw JournalError; only the journal's own thread uses this (journal.h), and
// it turns every exception into an error_code before anything crosses back to the io_context.

#include <cstdint>
#include <stdexcept>
#include <string>

struct sqlite3;
struct sqlite3_stmt;

namespace flexcast::cell {

/// A failed SQLite call; the message names the statement and SQLite's reason.
struct JournalError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// One prepared statement; bind with 1-based indexes, step() until it returns false.
class Statement {
 public:
  /// Prepares `sql` on `db`.
  Statement(sqlite3* db, const std::string& sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  /// Binds an integer.
  Statement& bind(int index, std::int64_t value);
  /// Binds a real.
  Statement& bind(int index, double value);
  /// Binds text.
  Statement& bind(int index, const std::string& value);
  /// Binds text (avoids the bool overload for literals).
  Statement& bind(int index, const char* value) { return bind(index, std::string(value)); }
  /// Binds an int.
  Statement& bind(int index, int value) { return bind(index, static_cast<std::int64_t>(value)); }
  /// Binds an unsigned int.
  Statement& bind(int index, std::uint32_t value) {
    return bind(index, static_cast<std::int64_t>(value));
  }
  /// Binds `values` to the parameters 1, 2, … in order.
  template <typename... Values>
  Statement& bind_all(const Values&... values) {
    int index = 0;
    (bind(++index, values), ...);
    return *this;
  }
  /// Runs to the next row; false when done.
  bool step();
  /// Runs a statement that returns no rows.
  void run() {
    while (step()) {
    }
  }
  /// Integer column (0-based).
  std::int64_t integer(int column) const;
  /// Real column (0-based).
  double real(int column) const;
  /// Text column (0-based); "" for NULL.
  std::string text(int column) const;

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  std::string sql_;
};

/// One SQLite connection in WAL mode with synchronous=FULL (a commit is on disk when it returns).
class Db {
 public:
  /// Opens or creates the database file.
  explicit Db(const std::string& path);
  ~Db();
  Db(const Db&) = delete;
  Db& operator=(const Db&) = delete;
  /// Runs one or more statements without results.
  void exec(const std::string& sql);
  /// Prepares a statement.
  Statement prepare(const std::string& sql) { return Statement(db_, sql); }
  /// Row id of the last insert.
  std::int64_t last_insert_id() const;

 private:
  sqlite3* db_ = nullptr;
};

}  // namespace flexcast::cell
