// The robot link's health as the viewer shows it on a robot (ObservedBackend::linkJson): the status
// rate over the last seconds of wall time, the longest gap between two statuses and how many came
// late, from when the statuses really arrived.

#include "speedy/engine/view_state.hpp"

#include <chrono>
#include <thread>

#include <gtest/gtest.h>

#include "controller/controller_test_support.hpp"

namespace speedy::engine {
namespace {

// A backend around a scripted robot (its statuses come as fast as they are asked for).
class ScriptedBackend : public TrialBackend {
 public:
  robot::RobotBase& base() override { return robot; }
  controller::VisionSource& vision() override { return vision_; }
  TruthFn truth() override { return {}; }
  const world::DockStation* dock() const override { return nullptr; }

  controller::testing::ScriptedRobot robot;

 private:
  controller::testing::ScriptedVision vision_;
};

void sleepMs(int ms) { std::this_thread::sleep_for(std::chrono::milliseconds(ms)); }

TEST(ViewLink, CountsTheStatusesTheirRateAndTheLateOnes) {
  ScriptedBackend inner;
  ObservedBackend observed(inner, {});
  EXPECT_EQ(observed.linkJson()["statuses"], 0);
  EXPECT_EQ(observed.linkJson()["status_hz"], 0.0);
  // 20 statuses 50 ms apart, then one after 400 ms of silence, then two more on time.
  for (int k = 0; k < 20; ++k) {
    ASSERT_TRUE(observed.base().nextStatus().ok);
    sleepMs(50);
  }
  sleepMs(350);
  for (int k = 0; k < 3; ++k) {
    ASSERT_TRUE(observed.base().nextStatus().ok);
    sleepMs(50);
  }
  const nlohmann::json link = observed.linkJson();
  EXPECT_EQ(link["statuses"], 23);
  EXPECT_EQ(link["late"], 1) << link.dump();
  EXPECT_GE(link["longest_gap_ms"].get<double>(), 400.0) << link.dump();
  EXPECT_LT(link["longest_gap_ms"].get<double>(), 1000.0) << link.dump();
  // In the last 2 s: about 30 of the 50 ms statuses' worth, fewer for the silence.
  EXPECT_GT(link["status_hz"].get<double>(), 5.0) << link.dump();
  EXPECT_LE(link["status_hz"].get<double>(), 11.5) << link.dump();

  // Out of the window, the gap no longer counts; the late one still does.
  sleepMs(2100);
  const nlohmann::json later = observed.linkJson();
  EXPECT_EQ(later["status_hz"], 0.0) << later.dump();
  EXPECT_EQ(later["longest_gap_ms"], 0.0) << later.dump();
  EXPECT_EQ(later["late"], 1);
}

}  // namespace
}  // namespace speedy::engine
