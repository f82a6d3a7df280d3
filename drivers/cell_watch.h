#pragma once
// Telemetry of a cell on its one io_context: every period, one snapshot of each given device
// (each carrying its own time from the drivers' clock), handed to one callback.
//
//   start ─► timer(period) ─► read() printer, dispenser, tilt ─► sample(snapshot) ─► timer …
//            stop() or destruction ends it; no sample runs after that.

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>

#include "drivers/dispenser/dispenser.h"
#include "drivers/printer/printer.h"
#include "drivers/tilt/tilt_table.h"

namespace flexcast::drivers {

/// One sample of the cell: the devices given to CellWatch (absent ones stay empty).
struct CellSnapshot {
  std::optional<PrinterStatus> printer;      ///< printer.read()
  std::optional<DispenserStatus> dispenser;  ///< dispenser.read()
  std::optional<TiltStatus> tilt;            ///< tilt.read()
  std::uint64_t sequence = 0;                ///< samples taken before this one
};

/// The devices a CellWatch samples (null = not present; each must outlive the watch).
struct CellDevices {
  const Printer* printer = nullptr;      ///< sampled with read()
  const Dispenser* dispenser = nullptr;  ///< sampled with read()
  const TiltTable* tilt = nullptr;       ///< sampled with read()
};

/// Samples the given devices every `period` (wall time) on `io` until stopped.
class CellWatch {
 public:
  /// Receives each sample (on the io_context's thread).
  using SampleHandler = std::function<void(const CellSnapshot&)>;
  /// Starts sampling at once; the first sample comes after one period.
  CellWatch(boost::asio::io_context& io, const CellDevices& devices,
            std::chrono::steady_clock::duration period, SampleHandler sample);
  /// Stops sampling.
  ~CellWatch();
  CellWatch(const CellWatch&) = delete;
  CellWatch& operator=(const CellWatch&) = delete;
  /// Stops sampling; no sample runs afterwards.
  void stop();

 private:
  void schedule();
  CellSnapshot take();

  CellDevices devices_;
  std::chrono::steady_clock::duration period_;
  SampleHandler sample_;
  boost::asio::steady_timer timer_;
  std::uint64_t sequence_ = 0;
  std::shared_ptr<bool> alive_ = std::make_shared<bool>(true);
};

}  // namespace flexcast::drivers
