#pragma once
// The cell's journal: one SQLite file in WAL mode (synchronous=FULL), so what the controller
// wrote before a device command is on disk before the command goes out.
//
// Design note: journal writes must not stall the drivers. Every driver runs on the cell's one
// io_context thread, and an fsync'ed SQLite commit can take milliseconds to tens of
// milliseconds. So the journal owns a thread of its own with the only SQLite connection:
//
//   io thread: write(work, done) ──► queue ──► journal thread: BEGIN; work(db); COMMIT (fsync)
//                                                   │
//   io thread: done(error_code) ◄── post(io) ◄──────┘  (latency measured, errors caught here)
//
// The io thread never blocks on SQLite: polling timers, serial reads and Modbus completions keep
// running while a commit is on its way to the disk. Ordering is kept: writes commit in the order
// they were queued, and the controller issues a device command only from the `done` of the write
// that records it ("written before"), and journals the result from the device's completion
// ("written after"). read_now() is for start-up only (before the cell runs): it waits.

#include <boost/asio/io_context.hpp>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <string>
#include <system_error>
#include <thread>

#include "cell/journal/sqlite_db.h"

namespace flexcast::cell {

/// Journal write latency and counts (for /metrics).
struct JournalStats {
  std::uint64_t writes = 0;     ///< transactions committed
  std::uint64_t failures = 0;   ///< transactions that failed
  double last_latency_ms = 0;   ///< queue-to-commit time of the last write, ms
  double max_latency_ms = 0;    ///< worst queue-to-commit time, ms
  double total_latency_ms = 0;  ///< sum of queue-to-commit times, ms
  std::size_t queued = 0;       ///< writes waiting for the journal thread
};

/// The SQLite journal with its own thread.
class Journal {
 public:
  /// One unit of work on the connection (runs on the journal thread inside a transaction).
  using Work = std::function<void(Db&)>;
  /// Completion of a write (runs on the io_context).
  using Done = std::function<void(std::error_code)>;

  /// A journal whose completions run on `io`; nothing is opened before open().
  explicit Journal(boost::asio::io_context& io);
  /// Finishes the queued writes and closes the file.
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  /// Opens (creating) the file, applies `schema`, starts the thread; false with error() on failure.
  bool open(const std::string& path, const std::string& schema);
  /// Why open() or the last write failed, for people.
  std::string error() const;
  /// Queues `work` as one transaction; `done` runs on the io_context once it is committed.
  void write(Work work, Done done);
  /// Runs `work` in a transaction on the journal thread and waits (start-up only); false on error.
  bool read_now(Work work);
  /// A copy of the counters.
  JournalStats stats() const;
  /// Finishes the queued writes and stops the thread.
  void close();

 private:
  struct Item {
    Work work;
    Done done;
    std::chrono::steady_clock::time_point queued;
    std::shared_ptr<std::promise<std::error_code>> waiter;  // read_now() only
  };
  void run();
  std::error_code execute(Item& item);

  boost::asio::io_context& io_;
  std::unique_ptr<Db> db_;
  std::thread thread_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Item> queue_;
  bool stopping_ = false;
  std::string error_;
  JournalStats stats_;
};

}  // namespace flexcast::cell
