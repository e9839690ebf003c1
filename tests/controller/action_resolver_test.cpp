// ARIA's priority resolver and desired-motion channels.

#include "speedy/controller/action_resolver.hpp"

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

namespace speedy::controller {
namespace {

// An action that returns a fixed desire (or nothing), records what it was given, and may run a
// side effect (activate or deactivate others) when it fires.
class FixedAction : public Action {
 public:
  FixedAction(std::string name, std::optional<DesiredMotion> desire)
      : Action(std::move(name)), desire_(std::move(desire)) {}
  std::optional<DesiredMotion> fire(const DesiredMotion& current_desired,
                                    const CycleContext&) override {
    ++fire_count;
    seen_current.push_back(current_desired);
    if (on_fire) on_fire();
    return desire_;
  }
  int fire_count = 0;
  std::vector<DesiredMotion> seen_current;
  std::function<void()> on_fire;

 private:
  std::optional<DesiredMotion> desire_;
};

DesiredMotion vel(double vel_mm_s, double strength) {
  DesiredMotion desired;
  desired.setVel(vel_mm_s, strength);
  return desired;
}

class ResolverTest : public ::testing::Test {
 protected:
  Resolution resolve() { return resolver.resolve(CycleContext{status, params, {}}); }

  robot::RobotStatus status;
  robot::Pioneer1Params params = robot::pioneer1();
  ActionResolver resolver;
};

TEST_F(ResolverTest, AriaDocumentedExampleResolvesToMinus100AtFullStrength) {
  // Priority 4 alone gives -400 @ 0.25. Priority 3 averages (-100*1.0 + 200*0.5)/1.5 = 0 with
  // strength 1.5 -> 1.0, and only 0.75 is left: (-400*0.25 + 0*0.75)/1.0 = -100 @ 1.0. Priority 1
  // finds the channel full.
  FixedAction p4("p4", vel(-400, 0.25));
  FixedAction p3a("p3a", vel(-100, 1.0));
  FixedAction p3b("p3b", vel(200, 0.5));
  FixedAction p1("p1", vel(500, 0.5));
  resolver.addAction(p1, 1);
  resolver.addAction(p3a, 3);
  resolver.addAction(p4, 4);
  resolver.addAction(p3b, 3);
  const Resolution result = resolve();
  EXPECT_DOUBLE_EQ(result.desired.vel().value(), -100.0);
  EXPECT_DOUBLE_EQ(result.desired.vel().strength(), 1.0);
  EXPECT_EQ(p1.fire_count, 1) << "a full channel does not stop lower priorities from firing";
  ASSERT_EQ(result.firings.size(), 4u);
  EXPECT_EQ(result.firings[0].name, "p4");
  EXPECT_EQ(result.firings[3].name, "p1");
}

TEST_F(ResolverTest, SamePriorityIsAveragedByStrength) {
  FixedAction a("a", vel(100, 0.2));
  FixedAction b("b", vel(400, 0.6));
  resolver.addAction(a, 5);
  resolver.addAction(b, 5);
  const Resolution result = resolve();
  EXPECT_DOUBLE_EQ(result.desired.vel().value(), (100 * 0.2 + 400 * 0.6) / 0.8);
  EXPECT_DOUBLE_EQ(result.desired.vel().strength(), 0.8);
}

TEST_F(ResolverTest, HigherPriorityAtFullStrengthCannotBeChanged) {
  FixedAction high("high", vel(50, 1.0));
  FixedAction low("low", vel(300, 1.0));
  resolver.addAction(low, 1);
  resolver.addAction(high, 2);
  const Resolution result = resolve();
  EXPECT_DOUBLE_EQ(result.desired.vel().value(), 50.0);
  EXPECT_DOUBLE_EQ(result.desired.vel().strength(), 1.0);
}

TEST_F(ResolverTest, LowerPriorityFillsOnlyTheStrengthLeft) {
  FixedAction high("high", vel(100, 0.4));
  FixedAction low("low", vel(300, 1.0));
  resolver.addAction(high, 2);
  resolver.addAction(low, 1);
  const Resolution result = resolve();
  EXPECT_DOUBLE_EQ(result.desired.vel().value(), 100 * 0.4 + 300 * 0.6);
  EXPECT_DOUBLE_EQ(result.desired.vel().strength(), 1.0);
}

TEST_F(ResolverTest, ChannelsResolveIndependently) {
  DesiredMotion turn;
  turn.setDeltaHeading(20.0);
  FixedAction high("turn", turn);
  FixedAction low("drive", vel(200, 1.0));
  resolver.addAction(high, 2);
  resolver.addAction(low, 1);
  const Resolution result = resolve();
  EXPECT_DOUBLE_EQ(result.desired.deltaHeading().value(), 20.0);
  EXPECT_DOUBLE_EQ(result.desired.vel().value(), 200.0);
}

TEST_F(ResolverTest, DeactivatedActionsAreSkipped) {
  FixedAction on("on", vel(100, 1.0));
  FixedAction off("off", vel(-300, 1.0));
  resolver.addAction(on, 1);
  resolver.addAction(off, 2);
  off.deactivate();
  const Resolution result = resolve();
  EXPECT_EQ(off.fire_count, 0);
  EXPECT_DOUBLE_EQ(result.desired.vel().value(), 100.0);
  ASSERT_EQ(result.firings.size(), 1u);
  EXPECT_EQ(result.firings[0].name, "on");
}

TEST_F(ResolverTest, NothingDesiredLeavesEveryChannelUnset) {
  FixedAction quiet("quiet", std::nullopt);
  resolver.addAction(quiet, 1);
  const Resolution result = resolve();
  EXPECT_EQ(quiet.fire_count, 1);
  EXPECT_FALSE(result.desired.isAnythingDesired());
}

TEST_F(ResolverTest, ActivatingALowerActionFiresItInTheSameCycle) {
  FixedAction first("first", std::nullopt);
  FixedAction next("next", vel(80, 1.0));
  resolver.addAction(first, 60);
  resolver.addAction(next, 59);
  next.deactivate();
  first.on_fire = [&] {
    next.activate();
    first.deactivate();
  };
  const Resolution result = resolve();
  EXPECT_EQ(next.fire_count, 1);
  EXPECT_DOUBLE_EQ(result.desired.vel().value(), 80.0);
}

TEST_F(ResolverTest, ActivatingAHigherActionFiresItNextCycle) {
  FixedAction higher("higher", vel(10, 1.0));
  FixedAction lower("lower", vel(80, 1.0));
  resolver.addAction(higher, 100);
  resolver.addAction(lower, 60);
  higher.deactivate();
  lower.on_fire = [&] { higher.activate(); };
  EXPECT_DOUBLE_EQ(resolve().desired.vel().value(), 80.0);
  EXPECT_EQ(higher.fire_count, 0);
  EXPECT_DOUBLE_EQ(resolve().desired.vel().value(), 10.0);
  EXPECT_EQ(higher.fire_count, 1);
}

TEST_F(ResolverTest, EachActionSeesWhatTheHigherPrioritiesResolvedTo) {
  FixedAction high("high", vel(100, 0.5));
  FixedAction mid("mid", vel(300, 0.5));
  FixedAction low("low", std::nullopt);
  resolver.addAction(high, 3);
  resolver.addAction(mid, 2);
  resolver.addAction(low, 1);
  resolve();
  ASSERT_EQ(high.seen_current.size(), 1u);
  EXPECT_FALSE(high.seen_current[0].isAnythingDesired());
  EXPECT_DOUBLE_EQ(mid.seen_current[0].vel().value(), 100.0);
  EXPECT_DOUBLE_EQ(mid.seen_current[0].vel().strength(), 0.5);
  EXPECT_DOUBLE_EQ(low.seen_current[0].vel().value(), 200.0);
  EXPECT_DOUBLE_EQ(low.seen_current[0].vel().strength(), 1.0);
}

TEST_F(ResolverTest, LimitsTakeTheSlowestWhateverThePriority) {
  DesiredMotion fast_limit;
  fast_limit.setMaxVel(300, 0.1);
  fast_limit.setMaxRotVel(40, 0.1);
  fast_limit.setMaxNegVel(-300, 0.1);
  DesiredMotion slow_limit;
  slow_limit.setMaxVel(100, 0.1);
  slow_limit.setMaxRotVel(10, 1.0);
  slow_limit.setMaxNegVel(-50, 1.0);
  FixedAction high("high", fast_limit);
  FixedAction low("low", slow_limit);
  FixedAction same_level("same", vel(0, 0.1));
  resolver.addAction(high, 9);
  resolver.addAction(low, 1);
  resolver.addAction(same_level, 9);
  const Resolution result = resolve();
  EXPECT_DOUBLE_EQ(result.desired.maxVel().value(), 100.0);
  EXPECT_DOUBLE_EQ(result.desired.maxRotVel().value(), 10.0);
  EXPECT_DOUBLE_EQ(result.desired.maxNegVel().value(), -50.0);
}

TEST_F(ResolverTest, LimitsOfOnePriorityTakeTheSlowest) {
  DesiredMotion a;
  a.setMaxVel(100);
  DesiredMotion b;
  b.setMaxVel(250);
  FixedAction first("a", a);
  FixedAction second("b", b);
  resolver.addAction(first, 4);
  resolver.addAction(second, 4);  // fires first (reverse order of addition)
  EXPECT_DOUBLE_EQ(resolve().desired.maxVel().value(), 100.0);
}

TEST_F(ResolverTest, AbsoluteHeadingBecomesADeltaFromTheRobotHeading) {
  status.odometry.heading_deg = 170.0;
  DesiredMotion face;
  face.setHeading(-170.0, 1.0);
  FixedAction action("face", face);
  resolver.addAction(action, 1);
  const Resolution result = resolve();
  EXPECT_NEAR(result.desired.deltaHeading().value(), 20.0, 1e-9);
  ASSERT_TRUE(result.firings[0].desired.has_value());
  EXPECT_FALSE(result.firings[0].desired->headingSet());
}

TEST_F(ResolverTest, RotVelHeldAboveExcludesLowerDeltaHeadings) {
  DesiredMotion spin;
  spin.setRotVel(0.0);
  DesiredMotion turn;
  turn.setDeltaHeading(30.0);
  FixedAction high("stop rotation", spin);
  FixedAction low("turn", turn);
  resolver.addAction(high, 2);
  resolver.addAction(low, 1);
  const Resolution result = resolve();
  EXPECT_TRUE(result.desired.rotVel().isSet());
  EXPECT_FALSE(result.desired.deltaHeading().isSet());
}

TEST_F(ResolverTest, EqualPrioritiesFireNewestFirst) {
  FixedAction a("a", std::nullopt);
  FixedAction b("b", std::nullopt);
  resolver.addAction(a, 5);
  resolver.addAction(b, 5);
  const Resolution result = resolve();
  ASSERT_EQ(result.firings.size(), 2u);
  EXPECT_EQ(result.firings[0].name, "b");
  EXPECT_EQ(resolver.findAction("a"), &a);
  EXPECT_EQ(resolver.findAction("zzz"), nullptr);
}

TEST(DesiredChannelTest, StrengthIsClampedAndTinyStrengthIsUnset) {
  DesiredChannel channel;
  channel.set(5.0, 3.0);
  EXPECT_DOUBLE_EQ(channel.strength(), 1.0);
  channel.set(5.0, 1e-9);
  EXPECT_FALSE(channel.isSet());
  EXPECT_DOUBLE_EQ(channel.strength(), 0.0);
}

TEST(DesiredMotionTest, SanityCheckBoundsNegativeLimits) {
  DesiredMotion desired;
  desired.setMaxVel(-20.0);
  desired.setMaxNegVel(30.0);
  desired.sanityCheck();
  EXPECT_DOUBLE_EQ(desired.maxVel().value(), 0.0);
  EXPECT_DOUBLE_EQ(desired.maxNegVel().value(), 0.0);
}

}  // namespace
}  // namespace speedy::controller
