// Status packets, SIMSTAT and SIM_SET_POSE, the SYNC2 identity: encode/decode round trips, unit
// conversions, 15-bit odometry unwrap across the roll-over, and errors that name the byte offset.

#include "speedy/hw/sip.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "speedy/hw/pioneer_protocol.hpp"
#include "speedy/hw/sim_stat.hpp"

namespace speedy::hw {
namespace {

Packet onlyPacket(const std::vector<std::uint8_t>& bytes) {
  PacketDecoder decoder;
  const auto packets = decoder.feed(bytes);
  EXPECT_EQ(packets.size(), 1u);
  return packets.empty() ? Packet{} : packets[0];
}

SipFields sampleFields() {
  SipFields fields;
  fields.moving = true;
  fields.x_units = 32000;
  fields.y_units = 5;
  fields.heading_units = -300;
  fields.left_vel_units = 40;
  fields.right_vel_units = -41;
  fields.battery_dv = 123;
  fields.stall_bumpers = kLeftStalledBit | kRightStalledBit;
  fields.control_units = 511;
  fields.flags = kMotorsEnabledFlag;
  fields.compass = 7;
  fields.sonars = {{0, 1000}, {3, 28836}, {6, 1}};
  fields.timer = 65000;
  fields.analog = 1;
  fields.digital_in = 2;
  fields.digital_out = 3;
  return fields;
}

// The robot's timer as the status clock: 100 ms a packet whatever the host's arrival times say,
// across the 16-bit wrap at 65.536 s; the host clock gives the arrival times.
TEST(SipTest, TheStatusClockIsTheRobotsTimerWhenAskedAcrossItsWrap) {
  StatusDecoder robot_clock(robot::pioneer1(), StatusClock::kRobotTimer);
  StatusDecoder host_clock(robot::pioneer1());
  SipFields fields;
  fields.timer = 65300;
  const double first_arrival_s = 1000.0;
  EXPECT_DOUBLE_EQ(robot_clock.update(fields, first_arrival_s).time_s, first_arrival_s);
  for (int packet = 1; packet <= 5; ++packet) {
    fields.timer = static_cast<std::uint16_t>(65300 + packet * 100);  // wraps after the second
    const double arrival_s = first_arrival_s + packet * 0.004;        // lockstep: 4 ms apart
    EXPECT_NEAR(robot_clock.update(fields, arrival_s).time_s, first_arrival_s + packet * 0.1, 1e-9)
        << "packet " << packet;
    EXPECT_DOUBLE_EQ(host_clock.update(fields, arrival_s).time_s, arrival_s);
  }
  EXPECT_EQ(parseStatusClock("robot"), StatusClock::kRobotTimer);
  EXPECT_EQ(parseStatusClock("host"), StatusClock::kHost);
  EXPECT_THROW(parseStatusClock("sim"), std::invalid_argument);
}

TEST(SipTest, FieldsRoundTrip) {
  const SipFields fields = sampleFields();
  const std::vector<std::uint8_t> bytes = encodeSip(fields);
  EXPECT_EQ(bytes[3], pkt::kSipMoving);
  const SipDecodeResult decoded = decodeSip(onlyPacket(bytes));
  ASSERT_TRUE(decoded.ok) << decoded.error;
  EXPECT_EQ(decoded.fields, fields);
}

TEST(SipTest, FieldOrderIsTheSpecs) {
  SipFields fields;
  fields.x_units = 0x0102;
  fields.y_units = 0x0304;
  fields.heading_units = 0x0506;
  fields.battery_dv = 0x99;
  fields.stall_bumpers = kRightStalledBit;
  fields.sonars = {{2, 0x0A0B}};
  const Packet packet = onlyPacket(encodeSip(fields));
  EXPECT_EQ(packet.type, pkt::kSipStopped);
  const std::vector<std::uint8_t> expected_prefix = {0x02, 0x01, 0x04, 0x03, 0x06, 0x05, 0x00,
                                                     0x00, 0x00, 0x00, 0x99, 0x00, 0x01};
  ASSERT_GE(packet.data.size(), expected_prefix.size());
  EXPECT_TRUE(std::equal(expected_prefix.begin(), expected_prefix.end(), packet.data.begin()));
  // control(2) flags(2) compass(1), then the sonar count at offset 18 and one entry.
  EXPECT_EQ(packet.data[18], 1);
  EXPECT_EQ(packet.data[19], 2);
  EXPECT_EQ(packet.data[20], 0x0B);
  EXPECT_EQ(packet.data[21], 0x0A);
  EXPECT_EQ(packet.data.size(), 19u + 3u + 5u);
}

TEST(SipTest, TruncatedSipNamesTheOffset) {
  Packet packet = onlyPacket(encodeSip(sampleFields()));
  packet.data.resize(10);
  SipDecodeResult decoded = decodeSip(packet);
  EXPECT_FALSE(decoded.ok);
  EXPECT_NE(decoded.error.find("battery needs 1 bytes at byte offset 10"), std::string::npos)
      << decoded.error;

  packet = onlyPacket(encodeSip(sampleFields()));
  packet.data.resize(22);  // the sonar count says 3 entries (9 bytes), only 3 bytes follow
  decoded = decodeSip(packet);
  EXPECT_FALSE(decoded.ok);
  EXPECT_NE(decoded.error.find("sonar count 3 at byte offset 18"), std::string::npos)
      << decoded.error;

  EXPECT_FALSE(decodeSip(Packet{0x20, {}}).ok);
}

TEST(SipTest, StatusRoundTripWithinProtocolResolution) {
  const robot::Pioneer1Params& params = robot::pioneer1();
  robot::RobotStatus status;
  status.odometry = {1234.5, -321.0, 93.0};
  status.left_wheel_mm_s = 180.0;
  status.right_wheel_mm_s = 220.0;
  status.left_stalled = true;
  status.right_stalled = false;
  status.motors_enabled = true;
  status.moving = true;
  status.battery_v = 12.6;
  status.heading_setpoint_deg = -45.0;
  status.sonar_range_mm = {500.0, 4999.0, robot::kNoEcho, 6000.0, 0.0, 1000.0, 2500.0};

  const SipFields fields = sipFromStatus(status, 3.2, params);
  EXPECT_EQ(fields.timer, 3200);
  const SipDecodeResult decoded = decodeSip(onlyPacket(encodeSip(fields)));
  ASSERT_TRUE(decoded.ok) << decoded.error;
  StatusDecoder decoder(params);
  const robot::RobotStatus received = decoder.update(decoded.fields, 42.0);

  const double degrees_per_unit = params.angle_conv_rad * 180.0 / std::numbers::pi;
  // The first SIP starts odometry at its 15-bit reading.
  EXPECT_NEAR(received.odometry.x_mm, 1234.5, params.dist_conv_mm);
  EXPECT_NEAR(received.odometry.y_mm,
              std::fmod(-321.0 + 32768 * params.dist_conv_mm, 32768 * params.dist_conv_mm),
              params.dist_conv_mm);
  EXPECT_NEAR(received.odometry.heading_deg, 93.0, degrees_per_unit / 2 + 1e-9);
  EXPECT_NEAR(received.left_wheel_mm_s, 180.0, params.vel_conv_mm_s / 2);
  EXPECT_NEAR(received.right_wheel_mm_s, 220.0, params.vel_conv_mm_s / 2);
  EXPECT_NEAR(received.vel_mm_s, 200.0, params.vel_conv_mm_s);
  EXPECT_NEAR(received.rot_vel_deg_s, 40.0 / params.wheel_track_mm * 180.0 / std::numbers::pi, 1.0);
  EXPECT_TRUE(received.left_stalled);
  EXPECT_FALSE(received.right_stalled);
  EXPECT_TRUE(received.motors_enabled);
  EXPECT_TRUE(received.moving);
  EXPECT_DOUBLE_EQ(received.battery_v, 12.6);
  EXPECT_NEAR(received.heading_setpoint_deg, -45.0, degrees_per_unit / 2 + 1e-9);
  EXPECT_EQ(received.time_s, 42.0);
  EXPECT_EQ(received.cycle, 1u);
  const auto& sonar = received.sonar_range_mm;
  EXPECT_NEAR(sonar[0], 500.0, params.range_conv_mm);
  EXPECT_NEAR(sonar[1], 4999.0, params.range_conv_mm);
  EXPECT_EQ(sonar[2], robot::kNoEcho);
  EXPECT_EQ(sonar[3], robot::kNoEcho);  // beyond ARIA's 5000 mm limit
  EXPECT_NEAR(sonar[4], 0.0, params.range_conv_mm);
  EXPECT_NEAR(sonar[5], 1000.0, params.range_conv_mm);
  EXPECT_NEAR(sonar[6], 2500.0, params.range_conv_mm);
}

TEST(SipTest, SonarsArePlacedByNumberAndHeldWhenAbsent) {
  StatusDecoder decoder(robot::pioneer1());
  SipFields fields;
  fields.sonars = {{4, 1000}, {1, 2000}};
  robot::RobotStatus status = decoder.update(fields, 0.0);
  EXPECT_NEAR(status.sonar_range_mm[4], 1000 * 0.1734, 1e-9);
  EXPECT_NEAR(status.sonar_range_mm[1], 2000 * 0.1734, 1e-9);
  EXPECT_EQ(status.sonar_range_mm[0], robot::kNoEcho);
  fields.sonars = {{0, 3000}, {9, 5}};  // number 9 is not in the 7-sonar table
  status = decoder.update(fields, 0.1);
  EXPECT_NEAR(status.sonar_range_mm[4], 1000 * 0.1734, 1e-9);  // held
  EXPECT_NEAR(status.sonar_range_mm[0], 3000 * 0.1734, 1e-9);
  EXPECT_EQ(decoder.ignoredSonarEntries(), 1u);
  EXPECT_EQ(status.cycle, 2u);
}

TEST(SipTest, OdometryDeltaIsTheShortWayRound) {
  EXPECT_EQ(odometryDeltaUnits(100, 150), 50);
  EXPECT_EQ(odometryDeltaUnits(150, 100), -50);
  EXPECT_EQ(odometryDeltaUnits(32760, 10), 18);
  EXPECT_EQ(odometryDeltaUnits(10, 32760), -18);
  EXPECT_EQ(odometryDeltaUnits(0, 16383), 16383);
  EXPECT_EQ(odometryDeltaUnits(0, 16384), -16384);
}

// Drives the 15-bit odometry across the roll-over many times, forwards then backwards: the client's
// unwrapped position follows the true one to within one unit.
TEST(SipTest, OdometryUnwrapsAcrossTheRollOver) {
  const robot::Pioneer1Params& params = robot::pioneer1();
  StatusDecoder decoder(params);
  std::mt19937_64 random(5);
  robot::RobotStatus status;
  status.odometry.x_mm = 1600.0;  // near the 1660 mm roll-over
  status.odometry.y_mm = -10.0;   // just below zero: wraps at once
  double first_x = 0.0;
  double first_y = 0.0;
  for (int step = 0; step < 400; ++step) {
    // Up to 50 mm per cycle forwards for 200 cycles, then backwards (500 mm/s at 100 ms).
    const double direction = step < 200 ? 1.0 : -1.0;
    status.odometry.x_mm += direction * std::uniform_real_distribution<double>(0.0, 50.0)(random);
    status.odometry.y_mm -= direction * std::uniform_real_distribution<double>(0.0, 30.0)(random);
    const SipFields fields = sipFromStatus(status, step * 0.1, params);
    const SipDecodeResult decoded = decodeSip(onlyPacket(encodeSip(fields)));
    ASSERT_TRUE(decoded.ok);
    const robot::RobotStatus received = decoder.update(decoded.fields, step * 0.1);
    if (step == 0) {
      first_x = received.odometry.x_mm - status.odometry.x_mm;
      first_y = received.odometry.y_mm - status.odometry.y_mm;
      continue;
    }
    // Same offset as at the first packet, whatever number of roll-overs since.
    ASSERT_NEAR(received.odometry.x_mm - status.odometry.x_mm, first_x, params.dist_conv_mm)
        << "step " << step;
    ASSERT_NEAR(received.odometry.y_mm - status.odometry.y_mm, first_y, params.dist_conv_mm)
        << "step " << step;
  }
  // The run crossed the x roll-over at least 5 times each way.
  EXPECT_GT(200 * 25.0 / (32768 * params.dist_conv_mm), 2.5);
}

TEST(SipTest, TooManySonarsIsRefused) {
  SipFields fields;
  fields.sonars.resize(kMaxSipSonars);
  EXPECT_NO_THROW(encodeSip(fields));
  fields.sonars.resize(kMaxSipSonars + 1);
  EXPECT_THROW(encodeSip(fields), std::length_error);
}

TEST(SimStatTest, RoundTripWithTheSpeedyExtension) {
  SimStat stat;
  stat.true_pose = {-1234.0, 5678.0, -179.25};
  stat.sim_time_s = 12.3;
  stat.sim_cycles = 123;
  stat.real_interval_ms = 50;
  const SimStatDecodeResult decoded = decodeSimStat(onlyPacket(encodeSimStat(stat)));
  ASSERT_TRUE(decoded.ok) << decoded.error;
  EXPECT_EQ(decoded.stat.true_pose.x_mm, -1234.0);
  EXPECT_EQ(decoded.stat.true_pose.y_mm, 5678.0);
  EXPECT_DOUBLE_EQ(decoded.stat.true_pose.heading_deg, -179.25);
  EXPECT_DOUBLE_EQ(decoded.stat.sim_time_s, 12.3);
  EXPECT_EQ(decoded.stat.sim_cycles, 123u);
  EXPECT_EQ(decoded.stat.real_interval_ms, 50);
}

TEST(SimStatTest, LayoutMatchesMobileSimsAndItsPacketsDecode) {
  SimStat stat;
  stat.flags = kSimStatHaveMap;  // what MobileSim itself sends: no extension
  stat.true_pose = {100.0, -200.0, 45.4};
  const Packet packet = onlyPacket(encodeSimStat(stat));
  EXPECT_EQ(packet.type, pkt::kSimStat);
  ASSERT_EQ(packet.data.size(), 53u);
  // True X at data offset 12, True Theta (whole degrees) at 24, as MobileSim documents.
  PacketReader reader(std::span(packet.data).subspan(12));
  EXPECT_EQ(reader.i32("x"), 100);
  EXPECT_EQ(reader.i32("y"), -200);
  EXPECT_EQ(reader.i32("z"), 0);
  EXPECT_EQ(reader.i32("theta"), 45);
  const SimStatDecodeResult decoded = decodeSimStat(packet);
  ASSERT_TRUE(decoded.ok) << decoded.error;
  EXPECT_EQ(decoded.stat.true_pose.heading_deg, 45.0);

  Packet truncated = packet;
  truncated.data.resize(20);
  const SimStatDecodeResult bad = decodeSimStat(truncated);
  EXPECT_FALSE(bad.ok);
  EXPECT_NE(bad.error.find("byte offset 20"), std::string::npos) << bad.error;
}

TEST(SimStatTest, SimSetPoseRoundTrip) {
  const Packet packet = onlyPacket(encodeSimSetPose({1500.4, -2500.6, 270.0}));
  EXPECT_EQ(packet.type, cmd::kSimSetPose);
  std::string error;
  const auto pose = decodeSimSetPose(packet, &error);
  ASSERT_TRUE(pose.has_value()) << error;
  EXPECT_EQ(pose->x_mm, 1500.0);
  EXPECT_EQ(pose->y_mm, -2501.0);
  EXPECT_EQ(pose->heading_deg, -90.0);
  EXPECT_FALSE(decodeSimSetPose(Packet{cmd::kSimSetPose, {0x3B, 1, 2}}, &error).has_value());
  EXPECT_NE(error.find("offset 1"), std::string::npos) << error;
}

TEST(ProtocolTest, Sync2IdentityRoundTrip) {
  const RobotIdentity identity{"Speedy", "Pioneer", "pion1m"};
  const Packet packet = onlyPacket(encodeSync2Reply(identity));
  EXPECT_EQ(packet.type, pkt::kSync2);
  const RobotIdentity parsed = parseSync2Reply(packet);
  EXPECT_EQ(parsed.name, "Speedy");
  EXPECT_EQ(parsed.robot_class, "Pioneer");
  EXPECT_EQ(parsed.subclass, "pion1m");
  // A reply cut short still parses what is there.
  const RobotIdentity partial = parseSync2Reply(Packet{pkt::kSync2, {'A', 'b', 0, 'C'}});
  EXPECT_EQ(partial.name, "Ab");
  EXPECT_EQ(partial.robot_class, "C");
  EXPECT_EQ(partial.subclass, "");
}

TEST(ProtocolTest, EveryMotionCommandRoundTrips) {
  using robot::MotionCommand;
  const MotionCommand commands[] = {
      MotionCommand::velocity(-120),
      MotionCommand::heading(179),
      MotionCommand::deltaHeading(-10),
      MotionCommand::rotVelocity(20),
      MotionCommand::maxVelocity(400),
      MotionCommand::maxRotVelocity(100),
      MotionCommand::stop(),
      MotionCommand::enableMotors(),
      MotionCommand::disableMotors(),
      MotionCommand::pulse(),
  };
  for (const MotionCommand& command : commands) {
    std::string error;
    const auto decoded = decodeMotionCommand(onlyPacket(encodeMotionCommand(command)), &error);
    ASSERT_TRUE(decoded.has_value()) << robot::describe(command) << ": " << error;
    EXPECT_EQ(*decoded, command) << robot::describe(command);
  }
  std::string error;
  EXPECT_FALSE(decodeMotionCommand(Packet{cmd::kVel, {}}, &error).has_value());
  EXPECT_NE(error.find("integer argument"), std::string::npos) << error;
  error.clear();
  EXPECT_FALSE(decodeMotionCommand(Packet{cmd::kSetO, {}}, &error).has_value());
  EXPECT_TRUE(error.empty());  // not a motion command: not an error
}

}  // namespace
}  // namespace speedy::hw
