#include "drivers/cell_watch.h"

namespace flexcast::drivers {

CellWatch::CellWatch(boost::asio::io_context& io, const CellDevices& devices,
                     std::chrono::steady_clock::duration period, SampleHandler sample)
    : devices_(devices), period_(period), sample_(std::move(sample)), timer_(io) {
  schedule();
}

CellWatch::~CellWatch() {
  stop();
}

void CellWatch::stop() {
  *alive_ = false;
  timer_.cancel();
}

void CellWatch::schedule() {
  std::weak_ptr<bool> alive = alive_;
  timer_.expires_after(period_);
  timer_.async_wait([this, alive](boost::system::error_code ec) {
    if (ec || alive.expired() || !*alive.lock()) return;
    const CellSnapshot snapshot = take();
    if (sample_) sample_(snapshot);
    if (!alive.expired() && *alive.lock()) schedule();
  });
}

CellSnapshot CellWatch::take() {
  CellSnapshot s;
  if (devices_.printer) s.printer = devices_.printer->read();
  if (devices_.dispenser) s.dispenser = devices_.dispenser->read();
  if (devices_.tilt) s.tilt = devices_.tilt->read();
  s.sequence = sequence_++;
  return s;
}

}  // namespace flexcast::drivers
