#include "cell/journal/journal.h"

#include <boost/asio/post.hpp>
#include <future>

namespace flexcast::cell {

Journal::Journal(boost::asio::io_context& io) : io_(io) {}

Journal::~Journal() {
  close();
}

bool Journal::open(const std::string& path, const std::string& schema) {
  try {
    db_ = std::make_unique<Db>(path);
    db_->exec(schema);
  } catch (const JournalError& e) {
    error_ = e.what();
    db_.reset();
    return false;
  }
  stopping_ = false;
  thread_ = std::thread([this] { run(); });
  return true;
}

std::string Journal::error() const {
  std::lock_guard lock(mutex_);
  return error_;
}

void Journal::write(Work work, Done done) {
  {
    std::lock_guard lock(mutex_);
    queue_.push_back({std::move(work), std::move(done), std::chrono::steady_clock::now(), nullptr});
  }
  wake_.notify_one();
}

bool Journal::read_now(Work work) {
  auto waiter = std::make_shared<std::promise<std::error_code>>();
  std::future<std::error_code> result = waiter->get_future();
  {
    std::lock_guard lock(mutex_);
    queue_.push_back({std::move(work), nullptr, std::chrono::steady_clock::now(), waiter});
  }
  wake_.notify_one();
  return !result.get();
}

JournalStats Journal::stats() const {
  std::lock_guard lock(mutex_);
  JournalStats copy = stats_;
  copy.queued = queue_.size();
  return copy;
}

void Journal::close() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_one();
  if (thread_.joinable()) thread_.join();
  db_.reset();
}

void Journal::run() {
  for (;;) {
    Item item;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) return;
      item = std::move(queue_.front());
      queue_.pop_front();
    }
    const std::error_code ec = execute(item);
    if (item.waiter) item.waiter->set_value(ec);
    if (item.done) boost::asio::post(io_, [done = std::move(item.done), ec] { done(ec); });
  }
}

std::error_code Journal::execute(Item& item) {
  std::error_code ec;
  try {
    db_->exec("BEGIN IMMEDIATE");
    try {
      item.work(*db_);
      db_->exec("COMMIT");
    } catch (...) {
      db_->exec("ROLLBACK");
      throw;
    }
  } catch (const JournalError& e) {
    ec = std::make_error_code(std::errc::io_error);
    std::lock_guard lock(mutex_);
    error_ = e.what();
    ++stats_.failures;
    return ec;
  }
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - item.queued)
          .count();
  std::lock_guard lock(mutex_);
  ++stats_.writes;
  stats_.last_latency_ms = ms;
  stats_.total_latency_ms += ms;
  if (ms > stats_.max_latency_ms) stats_.max_latency_ms = ms;
  return ec;
}

}  // namespace flexcast::cell
