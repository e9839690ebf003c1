// Monte Carlo localization in a walled room with furniture: tracking from a known start while the
// odometry drifts, global localization from nowhere, and the filter's bookkeeping. The sonar is
// simulated here by casting rays over each transducer's cone against the room's surfaces (the
// nearest wins), with noise.

#include "speedy/controller/nav/monte_carlo_localizer.hpp"

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "speedy/controller/nav/likelihood_field.hpp"
#include "speedy/robot/units.hpp"

namespace speedy::controller::nav {
namespace {

using world::Point2;

world::OrientedBox box(double x_mm, double y_mm, double length_mm, double width_mm,
                       double heading_deg = 0.0) {
  world::OrientedBox result;
  result.center = {x_mm, y_mm};
  result.length_mm = length_mm;
  result.width_mm = width_mm;
  result.heading_deg = heading_deg;
  return result;
}

// A 7 m x 5 m room, its furniture placed so that no two places sound alike.
world::LabMap furnishedRoom() {
  world::LabMap map;
  map.min_pos = {-3500, -2500};
  map.max_pos = {3500, 2500};
  const Point2 corners[] = {{-3500, -2500}, {3500, -2500}, {3500, 2500}, {-3500, 2500}};
  for (int k = 0; k < 4; ++k) map.walls.push_back({corners[k], corners[(k + 1) % 4]});
  for (const world::OrientedBox& footprint :
       {box(2300, 1600, 1600, 800), box(-2600, -1700, 700, 1400, 0), box(-800, 1900, 600, 600),
        box(1200, -1500, 500, 900, 30)}) {
    world::BoxObstacle obstacle;
    obstacle.footprint = footprint;
    map.obstacles.push_back(obstacle);
  }
  map.home = robot::Pose2D{0, 0, 0};
  return map;
}

std::vector<world::Segment> surfacesOf(const world::LabMap& map) {
  std::vector<world::Segment> surfaces = map.walls;
  for (const world::BoxObstacle& obstacle : map.obstacles) {
    const auto c = obstacle.footprint.corners();
    for (int k = 0; k < 4; ++k) surfaces.push_back({c[k], c[(k + 1) % 4]});
  }
  return surfaces;
}

// Distance along the ray from `from` in direction `heading_rad` to the first surface, or infinity.
double castRay(const std::vector<world::Segment>& surfaces, Point2 from, double heading_rad) {
  const double dx = std::cos(heading_rad), dy = std::sin(heading_rad);
  double nearest = std::numeric_limits<double>::infinity();
  for (const world::Segment& s : surfaces) {
    const double ex = s.b.x_mm - s.a.x_mm, ey = s.b.y_mm - s.a.y_mm;
    const double denominator = dx * ey - dy * ex;
    if (std::abs(denominator) < 1e-12) continue;
    const double wx = s.a.x_mm - from.x_mm, wy = s.a.y_mm - from.y_mm;
    const double along = (wx * ey - wy * ex) / denominator;
    const double at = (wx * dy - wy * dx) / denominator;
    if (along > 0 && at >= 0 && at <= 1) nearest = std::min(nearest, along);
  }
  return nearest;
}

// The room, a robot driving in it, its sonar and its drifting odometry.
class Drive {
 public:
  explicit Drive(const world::LabMap& map, robot::Pose2D start, std::uint64_t seed)
      : surfaces_(surfacesOf(map)), truth_(start), odometry_(start), random_(seed) {
    sense();
  }

  // One 100 ms cycle of a wanderer: forward at 300 mm/s, turning away from what the front
  // transducers hear within 900 mm. The odometry reads 3 % long and drifts 0.3 deg per cycle of
  // turning.
  void step() {
    const auto& r = status_.sonar_range_mm;
    const double front = std::min({r[2], r[3], r[4]});
    const bool turn = front < 900.0;
    const double left = std::min(r[0], r[1]), right = std::min(r[5], r[6]);
    const double turn_deg = turn ? (left > right ? 15.0 : -15.0) : 2.0;
    const double forward_mm = turn ? 0.0 : 30.0;
    const double heading = truth_.heading_deg * robot::kDegToRad;
    truth_.x_mm += forward_mm * std::cos(heading);
    truth_.y_mm += forward_mm * std::sin(heading);
    truth_.heading_deg = robot::wrapDeg(truth_.heading_deg + turn_deg);
    const double odometry_heading = odometry_.heading_deg * robot::kDegToRad;
    odometry_.x_mm += 1.03 * forward_mm * std::cos(odometry_heading);
    odometry_.y_mm += 1.03 * forward_mm * std::sin(odometry_heading);
    odometry_.heading_deg = robot::wrapDeg(odometry_.heading_deg + turn_deg + (turn ? 0.3 : 0.0));
    sense();
  }

  const robot::RobotStatus& status() const { return status_; }
  const robot::Pose2D& truth() const { return truth_; }
  // Carried elsewhere: the odometry does not notice.
  void kidnap(robot::Pose2D to) {
    truth_ = to;
    sense();
  }

 private:
  void sense() {
    std::normal_distribution<double> noise(0.0, 15.0);
    const double c = std::cos(truth_.heading_deg * robot::kDegToRad);
    const double s = std::sin(truth_.heading_deg * robot::kDegToRad);
    for (std::size_t i = 0; i < robot::kSonarCount; ++i) {
      const robot::SonarMount& mount = robot::pioneer1().sonars[i];
      const Point2 at{truth_.x_mm + c * mount.x_mm - s * mount.y_mm,
                      truth_.y_mm + s * mount.x_mm + c * mount.y_mm};
      // The nearest surface in the transducer's 30 deg cone, five rays as in the simulator.
      double range = std::numeric_limits<double>::infinity();
      for (const double offset_deg : {-15.0, -7.5, 0.0, 7.5, 15.0}) {
        range = std::min(range, castRay(surfaces_, at,
                                        (truth_.heading_deg + mount.heading_deg + offset_deg) *
                                            robot::kDegToRad));
      }
      status_.sonar_range_mm[i] = range < 5000.0 ? range + noise(random_) : robot::kNoEcho;
    }
    status_.odometry = odometry_;
    ++status_.cycle;
  }

  std::vector<world::Segment> surfaces_;
  robot::Pose2D truth_, odometry_;
  std::mt19937_64 random_;
  robot::RobotStatus status_;
};

double positionErrorMm(const robot::Pose2D& a, const robot::Pose2D& b) {
  return std::hypot(a.x_mm - b.x_mm, a.y_mm - b.y_mm);
}

TEST(LikelihoodField, IsTheDistanceToTheNearestSurface) {
  const LikelihoodField field(furnishedRoom());
  // 500 mm from the south wall, farther from everything else.
  EXPECT_NEAR(field.distanceMm({-500, -2000}), 500.0, 50.0);
  // The tilted box's nearest corner, 441 mm left of its centre.
  EXPECT_NEAR(field.distanceMm({0, -1500}), 1200.0 - 441.0, 50.0);
  EXPECT_NEAR(field.distanceMm({3400, 0}), 100.0, 50.0);
  EXPECT_NEAR(field.distanceMm({2300, 1600 - 400 - 200}), 200.0, 50.0);  // below the long desk
  EXPECT_NEAR(field.distanceMm({3600, 0}), 100.0, 50.0);  // outside the bounds, beyond the wall
}

TEST(LikelihoodField, ARayRunsToTheFirstSurface) {
  const LikelihoodField field(furnishedRoom());
  // East from the middle: the wall at x 3500 (the tilted box is south of the way).
  EXPECT_NEAR(field.rayMm({0, 0}, 1.0, 0.0, 5000.0), 3500.0, 50.0);
  // North from below the long desk: its south face at y 1200, not the wall behind it.
  EXPECT_NEAR(field.rayMm({2300, 0}, 0.0, 1.0, 5000.0), 1200.0, 50.0);
  // North-west at 45 deg, past the small box, to the north wall.
  const double diagonal = std::sqrt(0.5);
  EXPECT_NEAR(field.rayMm({0, 0}, -diagonal, diagonal, 9000.0), 2500.0 * std::sqrt(2.0), 60.0);
  // East into the box tilted by 30 deg, whose faces are drawn as diagonal runs of cells: its
  // west face, 250 / cos 30 deg = 289 mm before its centre (no slipping between the cells).
  EXPECT_NEAR(field.rayMm({0, -1500}, 1.0, 0.0, 5000.0), 1200.0 - 289.0, 60.0);
  // Nothing within reach: the reach.
  EXPECT_EQ(field.rayMm({0, 0}, 1.0, 0.0, 1000.0), 1000.0);
}

// A reading that ends short of the mapped wall (something the map does not hold stood in the
// beam) is weak evidence against the pose; one that ends beyond it (through the wall) is strong
// evidence: the beam model's short share tells the two apart, where both used to score only as
// the uniform share for what the map cannot explain.
TEST(MonteCarloLocalizer, AReadingShortOfTheMapCostsThePoseLessThanOneThroughAWall) {
  const world::LabMap map = furnishedRoom();
  // Facing the east wall, about 1.8 m on from the front transducer, nothing between.
  const robot::Pose2D pose{1500, 0, 0};
  Drive drive(map, pose, 3);
  std::size_t front = robot::kSonarCount;
  for (std::size_t i = 0; i < robot::kSonarCount; ++i) {
    if (robot::pioneer1().sonars[i].heading_deg == 0.0) front = i;
  }
  ASSERT_LT(front, robot::kSonarCount);
  const robot::RobotStatus as_mapped = drive.status();
  ASSERT_NEAR(as_mapped.sonar_range_mm[front], 1800.0, 150.0);
  robot::RobotStatus short_of_the_wall = as_mapped, through_the_wall = as_mapped;
  short_of_the_wall.sonar_range_mm[front] -= 1000.0;
  through_the_wall.sonar_range_mm[front] += 1000.0;
  const MonteCarloLocalizer localizer(map, {}, 1);
  const double mapped = localizer.sonarLogLikelihood(as_mapped, pose);
  const double short_of = localizer.sonarLogLikelihood(short_of_the_wall, pose);
  const double through = localizer.sonarLogLikelihood(through_the_wall, pose);
  EXPECT_GT(mapped, short_of + std::log(2.0));
  // More than twice as likely as an echo through the wall.
  EXPECT_GT(short_of, through + std::log(2.0));
  // Without the short share, the two are alike (to within the hit's far tail).
  LocalizerParams no_short;
  no_short.short_weight = 0.0;
  const MonteCarloLocalizer without(map, no_short, 1);
  EXPECT_NEAR(without.sonarLogLikelihood(short_of_the_wall, pose),
              without.sonarLogLikelihood(through_the_wall, pose), 0.05);
}

TEST(MonteCarloLocalizer, ATightBeliefInTheWrongPlaceIsNotConverged) {
  const world::LabMap map = furnishedRoom();
  Drive drive(map, {0, 0, 0}, 3);
  // Told, tightly, that it stands 1.5 m away facing north.
  MonteCarloLocalizer wrong(map, {}, 11);
  wrong.startAt({-1500, -1000, 90}, drive.status().odometry, 20.0, 1.0);
  MonteCarloLocalizer right(map, {}, 11);
  right.startAt(drive.truth(), drive.status().odometry, 20.0, 1.0);
  for (int cycle = 0; cycle < 60; ++cycle) {
    drive.step();
    wrong.update(drive.status());
    right.update(drive.status());
  }
  EXPECT_TRUE(right.estimate().converged);
  EXPECT_GT(right.estimate().fit, 0.85);
  EXPECT_LT(positionErrorMm(right.estimate().pose, drive.truth()), 150.0);
  // Wherever the wrong belief went, it does not explain the readings and says so.
  if (positionErrorMm(wrong.estimate().pose, drive.truth()) > 500.0) {
    EXPECT_LT(wrong.estimate().fit, 0.6);
    EXPECT_FALSE(wrong.estimate().converged);
  }
  EXPECT_GT(right.agreement(drive.status(), drive.truth()), 0.8);
  EXPECT_LT(right.agreement(drive.status(), {-1500, -1000, 90}), 0.5);
}

TEST(MonteCarloLocalizer, AGlobalStartConvergesOnlyAfterEnoughUpdates) {
  const world::LabMap map = furnishedRoom();
  Drive drive(map, {-1200, 600, 130}, 5);
  MonteCarloLocalizer localizer(map, {}, 13);
  localizer.startGlobal(drive.status().odometry);
  for (int cycle = 0; cycle < 900 && localizer.updates() < LocalizerParams{}.min_updates; ++cycle) {
    drive.step();
    localizer.update(drive.status());
    if (localizer.updates() < LocalizerParams{}.min_updates) {
      EXPECT_FALSE(localizer.estimate().converged) << "after " << localizer.updates();
    }
  }
}

TEST(MonteCarloLocalizer, TracksAKnownStartWhileTheOdometryDrifts) {
  const world::LabMap map = furnishedRoom();
  Drive drive(map, {0, 0, 0}, 3);
  MonteCarloLocalizer localizer(map, {}, 11);
  localizer.startAt(drive.truth(), drive.status().odometry, 100.0, 5.0);
  double worst_after_settling_mm = 0.0;
  for (int cycle = 0; cycle < 600; ++cycle) {
    drive.step();
    localizer.update(drive.status());
    if (cycle > 50) {
      worst_after_settling_mm = std::max(worst_after_settling_mm,
                                         positionErrorMm(localizer.estimate().pose, drive.truth()));
    }
  }
  const PoseEstimate estimate = localizer.estimate();
  EXPECT_TRUE(estimate.converged);
  EXPECT_LT(worst_after_settling_mm, 250.0);
  EXPECT_LT(std::abs(robot::wrapDeg(estimate.pose.heading_deg - drive.truth().heading_deg)), 6.0);
  // The odometry alone has drifted much farther.
  EXPECT_GT(positionErrorMm(drive.status().odometry, drive.truth()), 2 * worst_after_settling_mm);
}

TEST(MonteCarloLocalizer, PastThingsTheMapDoesNotHoldTheBeliefStaysOffWrongPlaces) {
  // The lab is not the map: a row of boxes it does not hold along the way, which the left
  // transducers hear for metres on end, short of the walls the map has there, and two more. The
  // echoes' likelihood falls at every particle alike, which is no sign of having been carried
  // off: particles drawn afresh where the map happens to have a surface at those ranges would
  // take the belief, tight, to a wrong place and keep it there. The belief may spread while the
  // map cannot tell; it is never tight and wrong, and it ends on the truth.
  const world::LabMap map = furnishedRoom();
  world::LabMap lab = map;
  for (const world::OrientedBox& footprint :
       {box(-400, 800, 2400, 200), box(-1300, -1400, 400, 400), box(3000, 900, 400, 400)}) {
    world::BoxObstacle unmapped;
    unmapped.footprint = footprint;
    lab.obstacles.push_back(unmapped);
  }
  Drive drive(lab, {-2000, 0, 0}, 3);
  MonteCarloLocalizer localizer(map, {}, 11);
  localizer.startAt(drive.truth(), drive.status().odometry, 100.0, 5.0);
  double worst_tight_mm = 0.0, worst_at_end_mm = 0.0;
  for (int cycle = 0; cycle < 300; ++cycle) {
    drive.step();
    localizer.update(drive.status());
    const double error_mm = positionErrorMm(localizer.estimate().pose, drive.truth());
    if (localizer.estimate().tight) worst_tight_mm = std::max(worst_tight_mm, error_mm);
    if (cycle >= 200) worst_at_end_mm = std::max(worst_at_end_mm, error_mm);
  }
  EXPECT_LT(worst_tight_mm, 500.0);
  EXPECT_LT(worst_at_end_mm, 150.0);
  EXPECT_TRUE(localizer.estimate().tight);
}

TEST(MonteCarloLocalizer, FindsItselfFromAnUnknownStart) {
  const world::LabMap map = furnishedRoom();
  Drive drive(map, {-1200, 600, 130}, 5);
  MonteCarloLocalizer localizer(map, {}, 13);
  localizer.startGlobal(drive.status().odometry);
  const std::size_t initial_particles = localizer.particles().size();
  int converged_at = -1;
  for (int cycle = 0; cycle < 900; ++cycle) {
    drive.step();
    localizer.update(drive.status());
    if (converged_at < 0 && localizer.estimate().converged &&
        positionErrorMm(localizer.estimate().pose, drive.truth()) < 300.0) {
      converged_at = cycle;
    }
  }
  ASSERT_GE(converged_at, 0) << "never converged near the truth";
  const PoseEstimate estimate = localizer.estimate();
  EXPECT_LT(positionErrorMm(estimate.pose, drive.truth()), 250.0);
  EXPECT_LT(std::abs(robot::wrapDeg(estimate.pose.heading_deg - drive.truth().heading_deg)), 8.0);
  // KLD sampling: a converged belief needs far fewer particles than the uniform one.
  EXPECT_LT(localizer.particles().size(), initial_particles / 4);
}

// Not one lucky run: from ten starts spread over the room, with ten seeds, global localization
// ends near the truth in at least nine within 90 s of wandering.
TEST(MonteCarloLocalizer, FindsItselfFromMostStarts) {
  const world::LabMap map = furnishedRoom();
  const robot::Pose2D starts[] = {{-1200, 600, 130},  {0, 0, 0},         {2000, -500, 90},
                                  {-2000, 1500, -45}, {500, -2000, 180}, {-300, 1200, 60},
                                  {2800, 200, -120},  {-1500, -800, 10}, {1000, 500, -170},
                                  {-2900, 300, 75}};
  int found = 0;
  std::string missed;
  for (std::uint64_t k = 0; k < std::size(starts); ++k) {
    Drive drive(map, starts[k], 100 + k);
    MonteCarloLocalizer localizer(map, {}, 200 + k);
    localizer.startGlobal(drive.status().odometry);
    for (int cycle = 0; cycle < 900; ++cycle) {
      drive.step();
      localizer.update(drive.status());
    }
    const PoseEstimate estimate = localizer.estimate();
    const bool near = estimate.converged && positionErrorMm(estimate.pose, drive.truth()) < 300.0;
    found += near ? 1 : 0;
    if (!near) missed += " " + std::to_string(k);
  }
  EXPECT_GE(found, 9) << "not localized from starts" << missed;
}

TEST(MonteCarloLocalizer, NoticesBeingCarriedOffAndFindsItselfAgain) {
  const world::LabMap map = furnishedRoom();
  Drive drive(map, {0, 0, 0}, 3);
  MonteCarloLocalizer localizer(map, {}, 11);
  localizer.startAt(drive.truth(), drive.status().odometry, 100.0, 5.0);
  for (int cycle = 0; cycle < 300; ++cycle) {
    drive.step();
    localizer.update(drive.status());
  }
  ASSERT_LT(positionErrorMm(localizer.estimate().pose, drive.truth()), 250.0);
  drive.kidnap({-2000, 1200, -100});
  double most_injected = 0.0;
  for (int cycle = 0; cycle < 1200; ++cycle) {
    drive.step();
    localizer.update(drive.status());
    most_injected = std::max(most_injected, localizer.lastInjectedShare());
  }
  EXPECT_GT(most_injected, 0.0);
  EXPECT_LT(positionErrorMm(localizer.estimate().pose, drive.truth()), 300.0);
}

TEST(MonteCarloLocalizer, StandingStillLeavesTheBeliefAlone) {
  const world::LabMap map = furnishedRoom();
  Drive drive(map, {0, 0, 0}, 3);
  MonteCarloLocalizer localizer(map, {}, 11);
  localizer.startGlobal(drive.status().odometry);
  const std::vector<Particle> before = localizer.particles();
  for (int k = 0; k < 20; ++k) EXPECT_FALSE(localizer.update(drive.status()));
  EXPECT_EQ(localizer.updates(), 0u);
  ASSERT_EQ(localizer.particles().size(), before.size());
  EXPECT_EQ(localizer.particles().front().pose, before.front().pose);
  EXPECT_FALSE(localizer.estimate().converged);
}

// A bare 6 m x 3 m room sounds the same turned by 180 deg about its centre: only the green
// rectangle on the floor near its east wall tells the two halves apart.
world::LabMap symmetricRoomWithGreen() {
  world::LabMap map;
  map.min_pos = {-3000, -1500};
  map.max_pos = {3000, 1500};
  const Point2 corners[] = {{-3000, -1500}, {3000, -1500}, {3000, 1500}, {-3000, 1500}};
  for (int k = 0; k < 4; ++k) map.walls.push_back({corners[k], corners[(k + 1) % 4]});
  world::GreenTape green;
  green.area = box(2000, 0, 420, 300, 90);
  map.green = green;
  map.home = robot::Pose2D{0, 0, 0};
  return map;
}

// What the camera shows from `truth`: the rectangle's centre where it is in view (the floor point
// in the robot frame), nothing otherwise.
GreenSighting sightingFrom(const MonteCarloLocalizer& localizer, const world::LabMap& map,
                           const robot::Pose2D& truth) {
  GreenSighting sighting;
  sighting.usable = true;
  if (localizer.greenInView(truth)) {
    const double c = std::cos(truth.heading_deg * robot::kDegToRad);
    const double s = std::sin(truth.heading_deg * robot::kDegToRad);
    const double dx = map.green->area.center.x_mm - truth.x_mm;
    const double dy = map.green->area.center.y_mm - truth.y_mm;
    sighting.floor_mm = Eigen::Vector2d(c * dx + s * dy, -s * dx + c * dy);
  }
  return sighting;
}

TEST(MonteCarloLocalizer, TheGreenRectangleIsInViewOnlyAheadWithinRangeAndUnhidden) {
  world::LabMap map = symmetricRoomWithGreen();
  const MonteCarloLocalizer localizer(map, {}, 1);
  EXPECT_TRUE(localizer.greenInView({1000, 0, 0}));     // 1 m before it, facing it
  EXPECT_FALSE(localizer.greenInView({1000, 0, 180}));  // facing away
  EXPECT_FALSE(localizer.greenInView({1000, 0, 60}));   // out of the image's side
  EXPECT_FALSE(localizer.greenInView({1800, 0, 0}));    // under the camera's near edge
  EXPECT_FALSE(localizer.greenInView({-500, 0, 0}));    // beyond the detector's range
  world::BoxObstacle crate;
  crate.footprint = box(1500, 0, 200, 600);
  map.obstacles.push_back(crate);
  EXPECT_FALSE(MonteCarloLocalizer(map, {}, 1).greenInView({1000, 0, 0}));  // hidden
}

// Global localization in a room that sounds the same both ways: with the camera, the belief
// settles on the truth from ten starts and seeds, every time (without it, 5 of 10 settled on the
// mirror image: the sonar cannot tell them apart).
TEST(MonteCarloLocalizer, TheGreenRectangleTellsMirrorPlacesApart) {
  const world::LabMap map = symmetricRoomWithGreen();
  int settled_on_truth = 0, resets = 0;
  std::string missed;
  for (std::uint64_t k = 0; k < 10; ++k) {
    // The wanderer circles (0.86 m radius) past the rectangle, facing it on the circle's south.
    const double kd = static_cast<double>(k);
    Drive drive(map, {900 + 30 * kd, -650 + 20 * kd, -10 + 2 * kd}, 300 + k);
    MonteCarloLocalizer localizer(map, {}, 400 + k);
    localizer.startGlobal(drive.status().odometry);
    for (int cycle = 0; cycle < 600; ++cycle) {
      drive.step();
      localizer.update(drive.status(), sightingFrom(localizer, map, drive.truth()));
      resets += localizer.lastResetFromCamera() ? 1 : 0;
    }
    const PoseEstimate estimate = localizer.estimate();
    const bool near = estimate.converged && positionErrorMm(estimate.pose, drive.truth()) < 300.0;
    settled_on_truth += near ? 1 : 0;
    if (!near) missed += " " + std::to_string(k);
  }
  EXPECT_EQ(settled_on_truth, 10) << "settled elsewhere from starts" << missed;
  // Some beliefs sat on the mirror image when the rectangle came into view: the sighting reset.
  EXPECT_GT(resets, 0);
}

// The rectangle out of view and none seen says nothing; seen where the map has it, the camera
// agrees; in view from the pose but not seen, it disagrees: the fit counts it.
TEST(MonteCarloLocalizer, TheCameraCountsInTheFitOnlyWhenItIsInformative) {
  const world::LabMap map = symmetricRoomWithGreen();
  const MonteCarloLocalizer localizer(map, {}, 1);
  Drive drive(map, {1000, 0, 0}, 3);
  const robot::RobotStatus& status = drive.status();
  const double sonar_only = localizer.agreement(status, drive.truth());
  GreenSighting none;
  none.usable = true;
  const GreenSighting seen = sightingFrom(localizer, map, drive.truth());
  ASSERT_TRUE(seen.floor_mm);
  EXPECT_GT(localizer.agreement(status, drive.truth(), seen), sonar_only - 1e-9);
  EXPECT_LT(localizer.agreement(status, drive.truth(), none), sonar_only);
  // From the mirror place the same echoes, and the sighting lands far from the rectangle.
  const robot::Pose2D mirror{-1000, 0, 180};
  EXPECT_LT(localizer.agreement(status, mirror, seen), localizer.agreement(status, mirror));
  EXPECT_DOUBLE_EQ(localizer.agreement(status, mirror, none), localizer.agreement(status, mirror));
}

TEST(MonteCarloLocalizer, RefusesAnUpdateBeforeItStarts) {
  MonteCarloLocalizer localizer(furnishedRoom(), {}, 1);
  EXPECT_THROW(localizer.update({}), std::logic_error);
}

}  // namespace
}  // namespace speedy::controller::nav
