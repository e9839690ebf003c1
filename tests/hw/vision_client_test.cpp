// VisionClient against the real VisionServer and against scripted stand-ins: answers and their
// timestamps, deadlines, late and malformed replies, connect timeout, reconnection, polling mode.

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>

#include "speedy/hw/host_clock.hpp"
#include "speedy/hw/vision_client.hpp"
#include "speedy/hw/vision_server.hpp"
#include "vision_fixtures.hpp"

namespace speedy::hw {
namespace {

using robot::kNotSeen;
using robot::kYellowReportedY;
using robot::Landmark;
using robot::Observation;

using namespace std::string_literals;
using testing::ScriptedServer;
using testing::ScriptedSource;

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// A controllable clock for taken_at_s.
struct FakeClock {
  std::atomic<double> now_s{100.0};
  std::function<double()> function() {
    return [this] { return now_s.load(); };
  }
};

class VisionClientTest : public ::testing::Test {
 protected:
  void startServer(int port = 0) {
    VisionServerConfig config;
    config.port = port;
    config.sample_interval_s = 0.01;
    server_ = std::make_unique<VisionServer>(source_, config);
    port_ = server_->start();
    for (int k = 0; k < 200 && !server_->currentObservations().green.seen(); ++k) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ASSERT_TRUE(server_->currentObservations().green.seen());
  }

  VisionClientConfig clientConfig(int port) {
    VisionClientConfig config;
    config.port = port;
    config.clock = clock_.function();
    config.request_deadline_s = 0.1;
    config.connect_timeout_s = 0.2;
    return config;
  }

  ScriptedSource source_;
  std::unique_ptr<VisionServer> server_;
  int port_ = 0;
  FakeClock clock_;
};

TEST_F(VisionClientTest, GetsTheServersAnswersStampedWithTheRequestTime) {
  startServer();
  VisionClient client(clientConfig(port_));
  clock_.now_s = 12.5;
  const Observation green = client.latest(Landmark::kGreen);
  const robot::ObservationPair served = server_->currentObservations();
  ASSERT_TRUE(green.seen()) << client.lastError();
  EXPECT_EQ(green.x, served.green.x);
  EXPECT_EQ(green.y, served.green.y);
  EXPECT_DOUBLE_EQ(green.taken_at_s, 12.5);
  clock_.now_s = 12.6;
  const Observation yellow = client.latest(Landmark::kYellow);
  ASSERT_TRUE(yellow.seen());
  EXPECT_EQ(yellow.x, served.yellow.x);
  EXPECT_EQ(yellow.y, kYellowReportedY);
  EXPECT_DOUBLE_EQ(yellow.taken_at_s, 12.6);
  EXPECT_TRUE(client.connected());
  EXPECT_EQ(client.stats().connects, 1u);
  EXPECT_EQ(client.stats().answers, 2u);
}

TEST_F(VisionClientTest, NotSeenIsNotSeenWithItsTime) {
  startServer();
  source_.fail("lens cap on");
  for (int k = 0; k < 200 && server_->sourceError().empty(); ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  VisionClient client(clientConfig(port_));
  clock_.now_s = 7.0;
  const Observation green = client.latest(Landmark::kGreen);
  EXPECT_FALSE(green.seen());
  EXPECT_EQ(green.x, kNotSeen);
  EXPECT_DOUBLE_EQ(green.taken_at_s, 7.0);
  EXPECT_TRUE(client.lastError().empty());  // a valid answer, not a failure
}

TEST_F(VisionClientTest, SendsTheOriginalBytes) {
  ScriptedServer fake([](char request) { return request == '\0' ? ""s : "10 230\r\n"s; });
  VisionClient client(clientConfig(fake.port()));
  ASSERT_TRUE(client.request(Landmark::kGreen).seen());
  ASSERT_TRUE(client.request(Landmark::kYellow).seen());
  EXPECT_TRUE(client.sendFinish());
  for (int k = 0; k < 100 && fake.received().size() < 6; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_EQ(fake.received(),
            "0\0"s
            "1\0"s
            "2\0"s);
  EXPECT_FALSE(client.connected());
}

TEST_F(VisionClientTest, ASilentServerMeansNotSeenWithinTheDeadline) {
  ScriptedServer silent([](char) { return ""s; });
  VisionClientConfig config = clientConfig(silent.port());
  config.request_deadline_s = 0.05;
  VisionClient client(config);
  const auto start = std::chrono::steady_clock::now();
  const Observation green = client.request(Landmark::kGreen);
  const double elapsed_s = secondsSince(start);
  EXPECT_FALSE(green.seen());
  EXPECT_GE(elapsed_s, 0.045);
  EXPECT_LT(elapsed_s, 0.5);
  EXPECT_EQ(client.stats().timeouts, 1u);
  EXPECT_NE(client.lastError().find("no reply"), std::string::npos) << client.lastError();
}

TEST_F(VisionClientTest, ALateAnswerIsNotSeenAndNeverTakenForTheNextOne) {
  std::atomic<int> answer{0};
  ScriptedServer slow(
      [&answer](char request) {
        if (request == '\0') return ""s;
        return std::to_string(100 + answer++) + " 50\r\n";
      },
      0.15);
  VisionClientConfig config = clientConfig(slow.port());
  config.request_deadline_s = 0.05;
  VisionClient client(config);
  EXPECT_FALSE(client.request(Landmark::kGreen).seen());  // its answer "100 50" comes too late
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  config.request_deadline_s = 0.5;
  VisionClient patient(config);
  const Observation next = patient.request(Landmark::kGreen);
  ASSERT_TRUE(next.seen()) << patient.lastError();
  // The late client dropped its connection, so a fresh request never reads the stale "100 50".
  const Observation again = client.request(Landmark::kGreen);
  EXPECT_NE(again.x, 100);
  EXPECT_GE(client.stats().connects, 2u);
}

TEST_F(VisionClientTest, MalformedOrImplausibleRepliesAreNotSeen) {
  for (const std::string& reply : {"hello\r\n"s, "12\r\n"s, "ERR unknown request 'x'\r\n"s,
                                   "400 100\r\n"s, "160 -1\r\n"s, "1 2 3\r\n"s}) {
    ScriptedServer fake([&reply](char request) { return request == '\0' ? ""s : reply; });
    VisionClient client(clientConfig(fake.port()));
    const Observation green = client.request(Landmark::kGreen);
    EXPECT_FALSE(green.seen()) << reply;
    EXPECT_EQ(client.stats().malformed, 1u) << reply;
    EXPECT_NE(client.lastError().find("malformed"), std::string::npos) << client.lastError();
  }
  // An endless line without a newline is cut off and not seen.
  ScriptedServer endless(
      [](char request) { return request == '\0' ? ""s : std::string(300, '7'); });
  VisionClient client(clientConfig(endless.port()));
  EXPECT_FALSE(client.request(Landmark::kGreen).seen());
}

TEST_F(VisionClientTest, ConnectTimesOutOnAServerThatNeverAccepts) {
  // A listener with a full accept queue: the kernel drops further SYNs, so connect() hangs.
  ScriptedServer never([](char) { return ""s; }, 0.0, 0);
  std::vector<int> fillers;
  VisionClientConfig config = clientConfig(never.port());
  config.connect_timeout_s = 0.1;
  bool timed_out = false;
  // The scripted server accepts one connection at a time; keep that one and fill the queue.
  for (int k = 0; k < 8 && !timed_out; ++k) {
    VisionClient client(config);
    const auto start = std::chrono::steady_clock::now();
    client.request(Landmark::kGreen);
    const double elapsed_s = secondsSince(start);
    if (client.lastError().find("no answer within") != std::string::npos) {
      timed_out = true;
      EXPECT_GE(elapsed_s, 0.09);
      EXPECT_LT(elapsed_s, 0.5);
    }
    fillers.push_back(test::connectLoopback(never.port()));
  }
  for (const int fd : fillers) {
    if (fd >= 0) ::close(fd);
  }
  if (!timed_out) GTEST_SKIP() << "this kernel completes connects to a full accept queue";
}

TEST_F(VisionClientTest, ReconnectsWithBackoffWhenTheServerComesBack) {
  startServer();
  const int port = port_;
  server_->stop();
  VisionClientConfig config = clientConfig(port);
  config.reconnect_initial_backoff_s = 0.05;
  config.reconnect_max_backoff_s = 0.2;
  VisionClient client(config);
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(client.request(Landmark::kGreen).seen());  // refused: fast
  EXPECT_LT(secondsSince(start), 0.1);
  EXPECT_EQ(client.stats().connect_failures, 1u);
  EXPECT_FALSE(client.request(Landmark::kGreen).seen());  // within the backoff: not even tried
  EXPECT_EQ(client.stats().connect_failures, 1u);
  EXPECT_NE(client.lastError().find("next try"), std::string::npos) << client.lastError();

  startServer(port);
  bool seen = false;
  for (int k = 0; k < 100 && !seen; ++k) {
    seen = client.request(Landmark::kGreen).seen();
    if (!seen) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_TRUE(seen) << client.lastError();
  EXPECT_EQ(client.stats().connects, 1u);
}

TEST_F(VisionClientTest, AServerRestartCostsAtMostOneObservation) {
  startServer();
  const int port = port_;
  VisionClient client(clientConfig(port));
  ASSERT_TRUE(client.request(Landmark::kGreen).seen());
  server_->stop();
  startServer(port);
  // The old connection is found closed before the request goes out and replaced at once.
  const Observation after = client.request(Landmark::kGreen);
  EXPECT_TRUE(after.seen()) << client.lastError();
  EXPECT_EQ(client.stats().connects, 2u);
}

TEST_F(VisionClientTest, BackgroundPollingKeepsTheWantedLandmarkFresh) {
  startServer();
  VisionClientConfig config = clientConfig(port_);
  config.background_polling = true;
  config.poll_period_s = 0.02;
  VisionClient client(config);
  Observation green = client.latest(Landmark::kGreen);
  for (int k = 0; k < 100 && !green.seen(); ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    green = client.latest(Landmark::kGreen);
  }
  ASSERT_TRUE(green.seen());
  // Yellow was never asked for yet: nothing, and never-taken (-infinity), until the poller switches.
  Observation yellow = client.latest(Landmark::kYellow);
  EXPECT_TRUE(!yellow.seen() || std::isfinite(yellow.taken_at_s));
  for (int k = 0; k < 100 && !yellow.seen(); ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    yellow = client.latest(Landmark::kYellow);
  }
  ASSERT_TRUE(yellow.seen());
  // The stamps move with the clock: a controller can tell fresh from stale.
  clock_.now_s = 500.0;
  std::this_thread::sleep_for(std::chrono::milliseconds(80));
  EXPECT_DOUBLE_EQ(client.latest(Landmark::kYellow).taken_at_s, 500.0);
  // A frozen server: the stamps stop advancing.
  server_->stop();
  clock_.now_s = 600.0;
  std::this_thread::sleep_for(std::chrono::milliseconds(80));
  const Observation frozen = client.latest(Landmark::kYellow);
  EXPECT_TRUE(!frozen.seen() || frozen.taken_at_s < 600.0);
}

TEST_F(VisionClientTest, FinishReachesTheServer) {
  startServer();
  VisionClient client(clientConfig(port_));
  ASSERT_TRUE(client.request(Landmark::kYellow).seen());
  EXPECT_TRUE(client.sendFinish());
  EXPECT_TRUE(server_->waitForFinish(1.0));
}

TEST_F(VisionClientTest, EndingTheSessionThroughTheInterfaceSendsFinish) {
  startServer();
  VisionClient client(clientConfig(port_));
  robot::VisionSource& source = client;
  ASSERT_TRUE(source.latest(Landmark::kGreen).seen());
  source.endSession();
  EXPECT_TRUE(server_->waitForFinish(1.0));
  EXPECT_FALSE(client.connected());
}

// A client made with no clock stamps its observations on hostClockS(), the clock of the Pioneer
// client's status packets (RobotStatus::time_s) and of the capture camera's frames, so the
// controller's age checks hold without the caller passing the right clock.
TEST_F(VisionClientTest, ADefaultClientStampsOnTheStatusPacketsClock) {
  startServer();
  VisionClientConfig config;
  config.port = port_;
  VisionClient client(config);
  const double before_s = hostClockS();
  const Observation green = client.latest(Landmark::kGreen);
  const double after_s = hostClockS();
  ASSERT_TRUE(green.seen()) << client.lastError();
  EXPECT_GE(green.taken_at_s, before_s);
  EXPECT_LE(green.taken_at_s, after_s);
  // So its age, as the controller computes it from a status stamped now, is a few milliseconds.
  EXPECT_LT(hostClockS() - green.taken_at_s, 1.0);
}

TEST_F(VisionClientTest, EveryEndingWorksAgainstOurServer) {
  startServer();
  for (const RequestEnding ending :
       {RequestEnding::kNul, RequestEnding::kNewline, RequestEnding::kCrLf, RequestEnding::kNone}) {
    VisionClientConfig config = clientConfig(port_);
    config.request_ending = ending;
    VisionClient client(config);
    for (int k = 0; k < 3; ++k) {
      EXPECT_TRUE(client.request(Landmark::kGreen).seen()) << static_cast<int>(ending);
    }
  }
}

}  // namespace
}  // namespace speedy::hw
