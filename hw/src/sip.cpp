#include "speedy/hw/sip.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "speedy/hw/pioneer_protocol.hpp"
#include "speedy/robot/firmware_motion_model.hpp"

namespace speedy::hw {

namespace {

double degreesPerUnit(const robot::Pioneer1Params& params) {
  return params.angle_conv_rad * 180.0 / std::numbers::pi;
}

std::int16_t clampToInt16(double value) {
  return static_cast<std::int16_t>(std::clamp<long>(std::lround(value), -32768, 32767));
}

std::uint16_t odometryUnits(double position_mm, double dist_conv_mm) {
  const long long units = std::llround(position_mm / dist_conv_mm);
  return static_cast<std::uint16_t>(static_cast<unsigned long long>(units) & kOdometryMask);
}

}  // namespace

std::vector<std::uint8_t> encodeSip(const SipFields& fields) {
  if (fields.sonars.size() > kMaxSipSonars) {
    throw std::length_error("SIP with " + std::to_string(fields.sonars.size()) +
                            " sonar entries; at most " + std::to_string(kMaxSipSonars) + " fit");
  }
  PacketWriter writer;
  writer.u16(fields.x_units & kOdometryMask)
      .u16(fields.y_units & kOdometryMask)
      .i16(fields.heading_units)
      .i16(fields.left_vel_units)
      .i16(fields.right_vel_units)
      .u8(fields.battery_dv)
      .u16(fields.stall_bumpers)
      .i16(fields.control_units)
      .u16(fields.flags)
      .u8(fields.compass)
      .u8(static_cast<std::uint8_t>(fields.sonars.size()));
  for (const SonarEntry& sonar : fields.sonars) writer.u8(sonar.number).u16(sonar.range_units);
  writer.u16(fields.timer).u8(fields.analog).u8(fields.digital_in).u8(fields.digital_out);
  return encodePacket(fields.moving ? pkt::kSipMoving : pkt::kSipStopped, writer.data());
}

SipDecodeResult decodeSip(const Packet& packet) {
  SipDecodeResult result;
  if (!isSip(packet)) {
    result.error = "packet type " + std::to_string(packet.type) + " is not a SIP (0x32/0x33)";
    return result;
  }
  SipFields& fields = result.fields;
  PacketReader reader(packet.data);
  fields.moving = packet.type == pkt::kSipMoving;
  fields.x_units = reader.u16("x");
  fields.y_units = reader.u16("y");
  fields.heading_units = reader.i16("heading");
  fields.left_vel_units = reader.i16("left wheel velocity");
  fields.right_vel_units = reader.i16("right wheel velocity");
  fields.battery_dv = reader.u8("battery");
  fields.stall_bumpers = reader.u16("stall/bumper word");
  fields.control_units = reader.i16("control");
  fields.flags = reader.u16("flags");
  fields.compass = reader.u8("compass");
  const std::uint8_t sonar_count = reader.u8("sonar count");
  if (reader.ok() && reader.remaining() < 3u * sonar_count) {
    result.error = "sonar count " + std::to_string(sonar_count) + " at byte offset " +
                   std::to_string(reader.offset() - 1) + " needs " +
                   std::to_string(3 * sonar_count) + " bytes, the packet data has " +
                   std::to_string(reader.remaining()) + " left";
    return result;
  }
  for (int index = 0; index < sonar_count && reader.ok(); ++index) {
    SonarEntry entry;
    entry.number = reader.u8("sonar number");
    entry.range_units = reader.u16("sonar range");
    fields.sonars.push_back(entry);
  }
  fields.timer = reader.u16("timer");
  fields.analog = reader.u8("analog");
  fields.digital_in = reader.u8("digital in");
  fields.digital_out = reader.u8("digital out");
  if (!reader.ok()) {
    result.error = "SIP: " + reader.error();
    return result;
  }
  if ((fields.x_units & ~kOdometryMask) != 0 || (fields.y_units & ~kOdometryMask) != 0) {
    // Bit 15 is not part of the 15-bit odometry; tolerate it, as ARIA masks it.
    fields.x_units &= kOdometryMask;
    fields.y_units &= kOdometryMask;
  }
  result.ok = true;
  return result;
}

int odometryDeltaUnits(std::uint16_t previous_units, std::uint16_t current_units) {
  int delta = (static_cast<int>(current_units & kOdometryMask) -
               static_cast<int>(previous_units & kOdometryMask)) &
              kOdometryMask;
  if (delta >= 16384) delta -= 32768;
  return delta;
}

SipFields sipFromStatus(const robot::RobotStatus& status, double time_s,
                        const robot::Pioneer1Params& params) {
  SipFields fields;
  const double degrees_per_unit = degreesPerUnit(params);
  fields.moving = status.moving;
  fields.x_units = odometryUnits(status.odometry.x_mm, params.dist_conv_mm);
  fields.y_units = odometryUnits(status.odometry.y_mm, params.dist_conv_mm);
  fields.heading_units =
      clampToInt16(robot::wrapDeg(status.odometry.heading_deg) / degrees_per_unit);
  fields.left_vel_units = clampToInt16(status.left_wheel_mm_s / params.vel_conv_mm_s);
  fields.right_vel_units = clampToInt16(status.right_wheel_mm_s / params.vel_conv_mm_s);
  fields.battery_dv =
      static_cast<std::uint8_t>(std::clamp<long>(std::lround(status.battery_v * 10.0), 0, 255));
  fields.stall_bumpers = static_cast<std::uint16_t>((status.left_stalled ? kLeftStalledBit : 0) |
                                                    (status.right_stalled ? kRightStalledBit : 0));
  fields.control_units =
      clampToInt16(robot::wrapDeg(status.heading_setpoint_deg) / degrees_per_unit);
  fields.flags = status.motors_enabled ? kMotorsEnabledFlag : 0;
  const auto no_echo_units =
      static_cast<std::uint16_t>(std::ceil(params.sonar_max_range_mm / params.range_conv_mm));
  for (std::size_t index = 0; index < robot::kSonarCount; ++index) {
    const double range_mm = status.sonar_range_mm[index];
    std::uint16_t units = no_echo_units;
    if (std::isfinite(range_mm) && range_mm < params.sonar_max_range_mm) {
      units = static_cast<std::uint16_t>(
          std::clamp<long>(std::lround(std::max(range_mm, 0.0) / params.range_conv_mm), 0, 65535));
    }
    fields.sonars.push_back({static_cast<std::uint8_t>(index), units});
  }
  const long long time_ms = std::llround(std::max(time_s, 0.0) * 1000.0);
  fields.timer = static_cast<std::uint16_t>(time_ms & 0xFFFF);
  return fields;
}

StatusClock parseStatusClock(const std::string& text) {
  if (text == "host") return StatusClock::kHost;
  if (text == "robot") return StatusClock::kRobotTimer;
  throw std::invalid_argument("status clock '" + text + "': host or robot");
}

StatusDecoder::StatusDecoder(const robot::Pioneer1Params& params, StatusClock clock)
    : params_(params), clock_(clock) {
  reset();
}

void StatusDecoder::reset() {
  have_previous_ = false;
  cycle_ = 0;
  x_mm_ = y_mm_ = 0.0;
  sonar_range_mm_.fill(robot::kNoEcho);
}

robot::RobotStatus StatusDecoder::update(const SipFields& fields, double received_at_s) {
  if (!have_previous_) {
    x_mm_ = (fields.x_units & kOdometryMask) * params_.dist_conv_mm;
    y_mm_ = (fields.y_units & kOdometryMask) * params_.dist_conv_mm;
    timer_origin_s_ = received_at_s;
    timer_elapsed_ms_ = 0;
    have_previous_ = true;
  } else {
    // The 16-bit timer wraps every 65.5 s; packets come every 100 ms.
    timer_elapsed_ms_ += static_cast<std::uint16_t>(fields.timer - previous_timer_ms_);
    x_mm_ += odometryDeltaUnits(previous_x_units_, fields.x_units) * params_.dist_conv_mm;
    y_mm_ += odometryDeltaUnits(previous_y_units_, fields.y_units) * params_.dist_conv_mm;
  }
  previous_x_units_ = fields.x_units;
  previous_y_units_ = fields.y_units;
  previous_timer_ms_ = fields.timer;

  for (const SonarEntry& sonar : fields.sonars) {
    if (sonar.number >= robot::kSonarCount) {
      ++ignored_sonar_entries_;
      continue;
    }
    const double range_mm = sonar.range_units * params_.range_conv_mm;
    sonar_range_mm_[sonar.number] =
        range_mm >= params_.sonar_max_range_mm ? robot::kNoEcho : range_mm;
  }

  const double degrees_per_unit = degreesPerUnit(params_);
  robot::RobotStatus status;
  status.cycle = ++cycle_;
  status.time_s = clock_ == StatusClock::kHost
                      ? received_at_s
                      : timer_origin_s_ + static_cast<double>(timer_elapsed_ms_) / 1000.0;
  status.odometry.x_mm = x_mm_;
  status.odometry.y_mm = y_mm_;
  status.odometry.heading_deg = robot::wrapDeg(fields.heading_units * degrees_per_unit);
  status.left_wheel_mm_s = fields.left_vel_units * params_.vel_conv_mm_s;
  status.right_wheel_mm_s = fields.right_vel_units * params_.vel_conv_mm_s;
  status.vel_mm_s = (status.left_wheel_mm_s + status.right_wheel_mm_s) / 2.0;
  // From the wheel difference and the wheel track, as the simulator computes it. (ARIA's pion1m
  // DiffConvFactor of 1/300 would imply a 600 mm track; see Pioneer1Params::wheel_track_mm.)
  status.rot_vel_deg_s = (status.right_wheel_mm_s - status.left_wheel_mm_s) /
                         params_.wheel_track_mm * 180.0 / std::numbers::pi;
  status.left_stalled = (fields.stall_bumpers & kLeftStalledBit) != 0;
  status.right_stalled = (fields.stall_bumpers & kRightStalledBit) != 0;
  status.motors_enabled = (fields.flags & kMotorsEnabledFlag) != 0;
  status.moving = fields.moving;
  status.battery_v = fields.battery_dv / 10.0;
  status.heading_setpoint_deg = robot::wrapDeg(fields.control_units * degrees_per_unit);
  status.sonar_range_mm = sonar_range_mm_;
  return status;
}

}  // namespace speedy::hw
