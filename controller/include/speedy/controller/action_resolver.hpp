#pragma once
// ARIA's priority resolver (ArPriorityResolver), restated. Each cycle it walks the actions from the
// highest priority down:
//   - an action is fired only if it is active at the moment the walk reaches it, so an action that
//     activates a lower-priority one from inside fire() has it fire in the same cycle, while one it
//     activates above itself first fires next cycle;
//   - each action is given what the priorities above its own resolved to (the merged result so far;
//     ARIA since 2012, older releases passed the result before the previous priority level was
//     merged);
//   - an absolute heading an action sets is turned into a delta heading from the robot's current
//     heading right after it fires;
//   - the actions of one priority are averaged by strength, and that average is merged into the
//     result with whatever strength each channel has left (DesiredMotion explains the rules).
//
// Worked example (ARIA's documentation): priorities 4, 3, 3, 1 asking vel -400 @ 0.25, -100 @ 1.0,
// 200 @ 0.5, 500 @ 0.5. Priority 4 alone: -400 @ 0.25. Priority 3 averages to
// (-100 * 1.0 + 200 * 0.5) / 1.5 = 0 with strength 1.5, capped at 1.0; merged, it contributes only
// the 0.75 left: (-400 * 0.25 + 0 * 0.75) / 1.0 = -100 @ 1.0. Priority 1 finds the channel full and
// changes nothing: the result is -100 @ 1.0.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "speedy/controller/action.hpp"
#include "speedy/controller/desired_motion.hpp"

namespace speedy::controller {

// What one action said in one cycle.
struct ActionFiring {
  std::string name;
  int priority = 0;
  std::optional<DesiredMotion> desired;  // after accountForRobotHeading; empty: it returned nothing
};

struct Resolution {
  DesiredMotion desired;
  std::vector<ActionFiring> firings;  // in firing order
};

class ActionResolver {
 public:
  // Adds `action` at `priority` (higher fires first). The action is not owned and must outlive the
  // resolver. Actions of equal priority fire in the reverse order of addition, as ARIA's reverse
  // walk of its priority multimap does.
  void addAction(Action& action, int priority);

  // Fires the active actions and resolves their wishes for the robot in `context`.
  Resolution resolve(const CycleContext& context) const;

  // The action called `name`, or nullptr.
  Action* findAction(std::string_view name) const;
  std::size_t size() const { return entries_.size(); }

 private:
  struct Entry {
    Action* action;
    int priority;
  };
  std::vector<Entry> entries_;  // highest priority first
};

}  // namespace speedy::controller
