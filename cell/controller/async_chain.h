#pragma once
// Runs asynchronous steps one after the other on one io_context thread; the first step that
// reports an error ends the chain. Used by the controller's start, unhold, reset and recovery
// sequences, which are short lists of device calls.
//
//   step 1 ──next("")──► step 2 ──next("")──► … ──► done("")
//      └──next("why")────────────────────────────► done("why")

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace flexcast::cell {

/// Called by a step when it has finished: "" to go on, or why the chain stops.
using ChainNext = std::function<void(const std::string& error)>;
/// One step of a chain.
using ChainStep = std::function<void(ChainNext next)>;

/// Runs `steps` in order, then `done` with "" or the first error.
inline void run_chain(std::vector<ChainStep> steps, std::function<void(const std::string&)> done) {
  struct State {
    std::vector<ChainStep> steps;
    std::function<void(const std::string&)> done;
    std::size_t next = 0;
  };
  auto state = std::make_shared<State>(State{std::move(steps), std::move(done), 0});
  auto advance = std::make_shared<std::function<void(const std::string&)>>();
  *advance = [state, weak = std::weak_ptr(advance)](const std::string& error) {
    auto self = weak.lock();
    if (!error.empty() || state->next == state->steps.size() || !self) {
      state->done(error);
      return;
    }
    ChainStep& step = state->steps[state->next++];
    step([self](const std::string& e) { (*self)(e); });
  };
  (*advance)("");
}

}  // namespace flexcast::cell
