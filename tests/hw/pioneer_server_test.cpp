// The protocol emulator's defences, issue 12: a SIM_SET_POSE nothing can encode, a session whose
// packet makes the server throw, too many sessions, and a line that stops reading. None of them may
// end the emulator or slow the other sessions.

#include <gtest/gtest.h>

#include <sys/socket.h>

#include <stdexcept>
#include <thread>
#include <vector>

#include "link_fixtures.hpp"
#include "speedy/hw/pioneer_client.hpp"
#include "speedy/hw/pioneer_server.hpp"
#include "speedy/hw/robot_link.hpp"
#include "speedy/hw/sim_stat.hpp"
#include "speedy/hw/sip.hpp"
#include "speedy/hw/tcp_stream.hpp"

namespace speedy::hw {
namespace {

using robot::MotionCommand;
using testing::KinematicPioneer;
using testing::ServerThread;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// A PioneerServer on a free TCP port, run on its own thread.
struct TcpEmulator {
  explicit TcpEmulator(SimulatedPioneer& robot, PioneerServerConfig config = {}) {
    std::vector<std::string>* lines = &log;
    std::mutex* mutex = &log_mutex;
    config.log = [lines, mutex](const std::string& line) {
      std::lock_guard lock(*mutex);
      lines->push_back(line);
    };
    server = std::make_unique<PioneerServer>(robot, config);
    auto listener = std::make_unique<TcpListener>("127.0.0.1", 0);
    spec = "tcp:127.0.0.1:" + std::to_string(listener->port());
    server->addListener(std::move(listener));
    thread = std::make_unique<ServerThread>(*server);
  }
  ~TcpEmulator() { thread.reset(); }
  std::string logText() {
    std::lock_guard lock(log_mutex);
    std::string text;
    for (const std::string& line : log) text += line + "\n";
    return text;
  }

  std::unique_ptr<PioneerServer> server;
  std::unique_ptr<ServerThread> thread;
  std::string spec;
  std::mutex log_mutex;
  std::vector<std::string> log;
};

// Statuses for `seconds` while sending `command` each cycle; returns how many were good.
int drive(PioneerClient& client, const MotionCommand& command, double seconds) {
  int good = 0;
  const auto start = Clock::now();
  while (secondsSince(start) < seconds) {
    if (client.nextStatus().ok) ++good;
    client.send(command);
  }
  return good;
}

TEST(PioneerServerTest, ASimSetPoseBeyondWhatCanBeEncodedIsRefusedAndTheEmulatorRunsOn) {
  KinematicPioneer robot({1000.0, 2000.0, 0.0});
  TcpEmulator emulator(robot);
  auto client = connectPioneer(emulator.spec);
  // 47 mm short of INT32_MAX: driving on would overflow SIMSTAT's 32-bit fields.
  ASSERT_TRUE(client->simSetPose({2147483600.0, 0.0, 0.0}));
  EXPECT_GE(drive(*client, MotionCommand::velocity(300.0), 1.0), 7);
  const std::optional<SimStat> stat = client->querySimStat(1.0);
  ASSERT_TRUE(stat.has_value());
  EXPECT_LT(std::abs(stat->true_pose.x_mm), 10000.0);  // never moved out there
  EXPECT_FALSE(emulator.server->exitRequested());
  EXPECT_GE(emulator.server->stats().malformed_commands, 1u);
  EXPECT_NE(emulator.logText().find("SIM_SET_POSE: position (2147483600 mm, 0 mm) is beyond"),
            std::string::npos)
      << emulator.logText();
  // A pose in range still works.
  ASSERT_TRUE(client->simSetPose({5000.0, -3000.0, 90.0}));
  const std::optional<SimStat> moved = client->querySimStat(1.0);
  ASSERT_TRUE(moved.has_value());
  EXPECT_NEAR(moved->true_pose.x_mm, 5000.0, 100.0);
  client->shutdown();
}

TEST(SimStatTest, SimSetPoseBeyondTheBoundIsRefusedWithTheReason) {
  std::string error;
  const auto far = decodeSimSetPose(
      PacketDecoder().feed(encodeSimSetPose({0.0, -kMaxSimPoseMm - 1.0, 0.0})).front(), &error);
  EXPECT_FALSE(far.has_value());
  EXPECT_NE(error.find("beyond"), std::string::npos) << error;
  EXPECT_TRUE(decodeSimSetPose(
                  PacketDecoder().feed(encodeSimSetPose({kMaxSimPoseMm, 0.0, 0.0})).front(), &error)
                  .has_value());
}

// A robot whose SIM_SET_POSE throws, as a simulator may for a place it cannot hold.
class ThrowingPioneer : public KinematicPioneer {
 public:
  void setPose(const robot::Pose2D&) override { throw std::runtime_error("no room there"); }
};

TEST(PioneerServerTest, APacketThatMakesTheServerThrowClosesOnlyItsSession) {
  ThrowingPioneer robot;
  TcpEmulator emulator(robot);
  auto steady = connectPioneer(emulator.spec);
  PioneerClientConfig config;
  config.reconnect_after_s = 100.0;  // stays lost, so the test can see its session was closed
  auto rude = connectPioneer(emulator.spec, config);
  ASSERT_TRUE(rude->simSetPose({100.0, 100.0, 0.0}));
  bool rude_lost = false;
  const auto start = Clock::now();
  while (!rude_lost && secondsSince(start) < 2.0) rude_lost = !rude->nextStatus().ok;
  EXPECT_TRUE(rude_lost);
  // The emulator runs on and the other session keeps its status cycle.
  EXPECT_GE(drive(*steady, MotionCommand::velocity(100.0), 1.0), 7);
  EXPECT_FALSE(emulator.server->exitRequested());
  EXPECT_EQ(emulator.server->stats().sessions_failed, 1u);
  EXPECT_NE(emulator.logText().find("no room there"), std::string::npos) << emulator.logText();
  steady->shutdown();
}

TEST(PioneerServerTest, SessionsBeyondTheLimitAreRefused) {
  KinematicPioneer robot;
  PioneerServerConfig config;
  config.max_sessions = 2;
  TcpEmulator emulator(robot, config);
  auto first = connectPioneer(emulator.spec);
  auto second = connectPioneer(emulator.spec);
  PioneerClientConfig quick;
  quick.handshake_timeout_s = 0.5;
  EXPECT_THROW(connectPioneer(emulator.spec, quick), ConnectError);
  EXPECT_GE(emulator.server->stats().sessions_refused, 1u);
  EXPECT_NE(emulator.logText().find("refused: already 2 sessions"), std::string::npos);
  EXPECT_GE(drive(*first, MotionCommand::stop(), 0.5), 3);
  // A slot freed is a slot to have.
  second->shutdown();
  second.reset();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  auto third = connectPioneer(emulator.spec);
  EXPECT_TRUE(third->connected());
}

// A line that completes the handshake and then never takes a byte: each write waits out its
// deadline, as a full socket or a pseudo-terminal without a reader does.
class StalledLine : public ByteStream {
 public:
  StalledLine() {
    for (std::uint8_t sync = 0; sync <= 2; ++sync) append(encodeCommand(sync));
    append(encodeCommand(cmd::kOpen));
  }
  IoResult read(std::span<std::uint8_t> buffer, Deadline) override {
    const std::size_t count = std::min(buffer.size(), script_.size() - offset_);
    std::copy_n(script_.begin() + static_cast<std::ptrdiff_t>(offset_), count, buffer.begin());
    offset_ += count;
    return {count > 0 ? IoStatus::kOk : IoStatus::kTimeout, count, {}};
  }
  IoResult write(std::span<const std::uint8_t>, Deadline deadline) override {
    std::this_thread::sleep_until(deadline);
    return {IoStatus::kTimeout, 0, {}};
  }
  void close() override {}
  bool isOpen() const override { return true; }
  std::string describe() const override { return "stalled"; }

 private:
  void append(const std::vector<std::uint8_t>& bytes) {
    script_.insert(script_.end(), bytes.begin(), bytes.end());
  }
  std::vector<std::uint8_t> script_;
  std::size_t offset_ = 0;
};

TEST(PioneerServerTest, AStalledLineCannotSlowTheStatusCycle) {
  KinematicPioneer robot;
  PioneerServerConfig config;
  config.speed_factor = 0.0;  // unpaced: a cycle takes what the server spends on it
  config.max_queued_bytes = 512;
  PioneerServer server(robot, config);
  server.addLine(std::make_unique<StalledLine>());
  for (int k = 0; k < 5; ++k) server.runCycle();  // the handshake arrives
  ASSERT_EQ(server.openSessions(), 1);
  const auto start = Clock::now();
  for (int k = 0; k < 100; ++k) server.runCycle();
  // Waiting on the stalled line would cost at least a write deadline per status packet.
  EXPECT_LT(secondsSince(start), 0.5);
  EXPECT_EQ(server.stats().cycles, 105u);
  EXPECT_GT(server.stats().packets_dropped, 50u);  // whole packets, none cut
}

// The same over TCP: a client that completes the handshake and then never reads. Its socket fills,
// its queue passes the bound and the session is closed, while a client that reads gets every
// status, and no cycle waits on the full socket.
TEST(PioneerServerTest, ATcpClientThatStopsReadingIsClosedWhileTheOtherGetsEveryStatus) {
  KinematicPioneer robot;
  PioneerServerConfig config;
  config.speed_factor = 0.0;
  config.max_queued_bytes = 4096;
  PioneerServer server(robot, config);
  auto listener = std::make_unique<TcpListener>("127.0.0.1", 0);
  const int port = listener->port();
  server.addListener(std::move(listener));
  std::vector<std::uint8_t> handshake;
  for (std::uint8_t sync = 0; sync <= 2; ++sync) {
    const auto packet = encodeCommand(sync);
    handshake.insert(handshake.end(), packet.begin(), packet.end());
  }
  const auto open = encodeCommand(cmd::kOpen);
  handshake.insert(handshake.end(), open.begin(), open.end());
  auto stalled = TcpStream::connect("127.0.0.1", port, 2.0);
  // A small receive buffer, so its socket fills within a few hundred statuses, not megabytes.
  const int small = 2048;
  ::setsockopt(stalled->fd(), SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
  auto reader = TcpStream::connect("127.0.0.1", port, 2.0);
  ASSERT_TRUE(stalled->write(handshake, deadlineIn(1.0)).ok());
  ASSERT_TRUE(reader->write(handshake, deadlineIn(1.0)).ok());
  const auto opening = Clock::now();
  while (server.openSessions() < 2 && secondsSince(opening) < 5.0) server.runCycle();
  ASSERT_EQ(server.openSessions(), 2);

  PacketDecoder decoder;
  std::uint64_t statuses = 0;
  std::uint8_t buffer[4096];
  const auto readAll = [&] {
    while (true) {
      const IoResult got = reader->read(buffer, Clock::now());
      if (!got.ok()) return;
      for (const Packet& packet : decoder.feed(std::span(buffer, got.bytes))) {
        statuses += isSip(packet) ? 1 : 0;
      }
    }
  };
  readAll();
  const std::uint64_t read_before = statuses;
  int cycles = 0;
  const auto start = Clock::now();
  while (server.stats().sessions_stalled == 0 && cycles < 100000) {
    server.runCycle();
    ++cycles;
    readAll();
  }
  const double per_cycle_s = secondsSince(start) / cycles;
  EXPECT_EQ(server.stats().sessions_stalled, 1u);
  for (int k = 0; k < 10; ++k) server.runCycle();  // the closed session leaves
  EXPECT_EQ(server.openSessions(), 1);
  const auto drain = Clock::now();
  while (secondsSince(drain) < 0.2) readAll();
  // The reader got a status for every cycle: none was dropped for the stalled one's sake.
  EXPECT_GE(statuses - read_before, static_cast<std::uint64_t>(cycles));
  // Writes never wait: a cycle costs well under a millisecond even with the full socket.
  EXPECT_LT(per_cycle_s, 0.002) << cycles << " cycles";
  RecordProperty("cycles_until_the_stalled_session_closed", cycles);
}

// Lockstep: a client that answers every status gets the next one as soon as it has, far faster
// than the 10 a second of real time; one that stops answering gets them one wait apart, and each
// such cycle is counted.
TEST(PioneerServerTest, InLockstepTheNextStatusWaitsForTheAnswerOrTheBoundedWait) {
  KinematicPioneer robot({0, 0, 0});
  PioneerServerConfig config;
  config.lockstep = true;
  config.lockstep_wait_s = 0.1;
  TcpEmulator emulator(robot, config);
  auto client = connectPioneer(emulator.spec);
  ASSERT_TRUE(client->nextStatus().ok);

  const auto start = Clock::now();
  int answered = 0;
  while (answered < 100) {
    ASSERT_TRUE(client->nextStatus().ok) << emulator.logText();
    client->send(MotionCommand::velocity(100));
    ++answered;
  }
  const double answering_s = secondsSince(start);
  EXPECT_LT(answering_s, 3.0) << "100 answered cycles took as long as 30 s of simulated time";
  const std::uint64_t expired_while_answering = emulator.server->stats().lockstep_waits_expired;
  EXPECT_LE(expired_while_answering, 3u);

  // Silent: statuses keep coming, each after the bounded wait.
  const double robot_time_before_s = robot.timeS();
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  const double silent_simulated_s = robot.timeS() - robot_time_before_s;
  EXPECT_GE(silent_simulated_s, 0.5);
  EXPECT_LE(silent_simulated_s, 1.3) << "a silent client's cycles did not wait";
  EXPECT_GE(emulator.server->stats().lockstep_waits_expired - expired_while_answering, 5u);
}

}  // namespace
}  // namespace speedy::hw
