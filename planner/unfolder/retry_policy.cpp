#include "planner/unfolder/retry_policy.h"

namespace flexcast {

ExtractionOptions gentle_pull(const ExtractionOptions& standard, const RetryPolicy& policy) {
  ExtractionOptions gentle = standard;
  gentle.detach_acceleration = standard.detach_acceleration * policy.gentle_acceleration_fraction;
  gentle.move_acceleration = standard.move_acceleration * policy.gentle_acceleration_fraction;
  gentle.max_steps = standard.max_steps * policy.gentle_step_factor;
  gentle.extremity_starts = 0;
  return gentle;
}

}  // namespace flexcast
