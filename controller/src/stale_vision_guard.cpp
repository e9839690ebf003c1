#include <algorithm>
#include <cmath>

#include "speedy/controller/docking_actions.hpp"

namespace speedy::controller {

StaleVisionGuard::StaleVisionGuard(const DockingBoard& board)
    : Action("StaleVisionGuard"), board_(board) {}

std::optional<DesiredMotion> StaleVisionGuard::fire(const DesiredMotion&, const CycleContext&) {
  const ProfileSettings& settings = board_.settings;
  const double age_s = board_.request_age_s;
  const double limit_s = settings.vision_freshness_limit_s;
  const double start_s = std::min(settings.vision_slowdown_start_s, limit_s);
  if (!std::isfinite(limit_s) || age_s <= start_s) return std::nullopt;

  DesiredMotion desired;
  if (age_s < limit_s) {
    const double fraction = (limit_s - age_s) / (limit_s - start_s);
    const double max_vel_mm_s = settings.stale_reference_vel_mm_s * fraction;
    desired.setMaxVel(max_vel_mm_s);
    desired.setMaxNegVel(-max_vel_mm_s);
    return desired;
  }
  // Blind: stop, and keep everyone below from moving the robot.
  desired.setVel(0.0);
  desired.setRotVel(0.0);
  desired.setMaxVel(0.0);
  desired.setMaxNegVel(0.0);
  return desired;
}

}  // namespace speedy::controller
