#pragma once
// The standard status packet (SIP), type 0x32 (stopped) / 0x33 (moving), the robot sends every 100 ms
// (SPEC section 5). Three layers:
//   SipFields       the raw fields in protocol units, exactly as on the wire;
//   encodeSip / decodeSip   fields <-> packet bytes (pure; decode errors name the byte offset);
//   sipFromStatus / StatusDecoder   fields <-> robot::RobotStatus through robot::Pioneer1Params's
//                   conversion factors. The decoder is the client's state: 15-bit odometry unwrap and
//                   the last range of each sonar (a SIP carries only the sonars that fired).

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "speedy/hw/packet_codec.hpp"
#include "speedy/robot/pioneer1.hpp"
#include "speedy/robot/robot_status.hpp"

namespace speedy::hw {

struct SonarEntry {
  std::uint8_t number = 0;        // index into the sonar table (Pioneer1Params::sonars)
  std::uint16_t range_units = 0;  // x range_conv_mm
  bool operator==(const SonarEntry&) const = default;
};

// Stall/bumper word bits.
inline constexpr std::uint16_t kLeftStalledBit = 0x0001;   // bit 0 of the low byte
inline constexpr std::uint16_t kRightStalledBit = 0x0100;  // bit 0 of the high byte
// Flags word bit: motors enabled.
inline constexpr std::uint16_t kMotorsEnabledFlag = 0x0001;

struct SipFields {
  bool moving = false;              // type 0x33 when true, 0x32 when false
  std::uint16_t x_units = 0;        // 15 bits, x dist_conv_mm, wraps at 32768
  std::uint16_t y_units = 0;        // 15 bits, likewise
  std::int16_t heading_units = 0;   // x angle_conv_rad
  std::int16_t left_vel_units = 0;  // x vel_conv_mm_s
  std::int16_t right_vel_units = 0;
  std::uint8_t battery_dv = 0;      // decivolts
  std::uint16_t stall_bumpers = 0;  // see kLeftStalledBit / kRightStalledBit
  std::int16_t control_units = 0;   // heading setpoint, x angle_conv_rad
  std::uint16_t flags = 0;          // see kMotorsEnabledFlag
  std::uint8_t compass = 0;
  std::vector<SonarEntry> sonars;
  std::uint16_t timer = 0;
  std::uint8_t analog = 0;
  std::uint8_t digital_in = 0;
  std::uint8_t digital_out = 0;

  bool operator==(const SipFields&) const = default;
};

inline constexpr std::uint16_t kOdometryMask = 0x7FFF;
// The most sonar entries one SIP can carry (200-byte count limit).
inline constexpr std::size_t kMaxSipSonars = 57;

// The framed packet. Fields x/y are masked to 15 bits. Throws std::length_error when more than
// kMaxSipSonars sonar entries are given.
std::vector<std::uint8_t> encodeSip(const SipFields& fields);

struct SipDecodeResult {
  bool ok = false;
  std::string error;  // what was wrong, with the byte offset into the packet data
  SipFields fields;
};
// Decodes a packet of type 0x32/0x33. Extra bytes after digital out are allowed (later firmware
// appends fields) and ignored.
SipDecodeResult decodeSip(const Packet& packet);

// The signed change from one 15-bit odometry reading to the next, in [-16384, 16383] units: the
// shortest way round the 32768-unit circle. Valid while the robot moves less than half the circle
// (830 mm) between two packets, i.e. under 8 m/s at 100 ms per packet.
int odometryDeltaUnits(std::uint16_t previous_units, std::uint16_t current_units);

// What the robot side puts on the wire for a status (the emulator). Sonars: all kSonarCount entries,
// no echo (kNoEcho or beyond sonar_max_range_mm) sent as the first unit count at or beyond the
// maximum range, which a client reads as "no echo". `time_s` fills the timer field (milliseconds,
// modulo 65536).
SipFields sipFromStatus(const robot::RobotStatus& status, double time_s,
                        const robot::Pioneer1Params& params);

// Which clock a status's time_s is on: the host's, when the packet was received (a real robot: its
// packets come as time passes), or the robot's own millisecond timer field, unwrapped, from the
// host time of the first packet on (an emulator in lockstep, whose simulated time is not the
// host's).
enum class StatusClock { kHost, kRobotTimer };
StatusClock parseStatusClock(const std::string& text);  // "host" | "robot"

// The client side: turns successive SIPs into RobotStatus values.
class StatusDecoder {
 public:
  explicit StatusDecoder(const robot::Pioneer1Params& params,
                         StatusClock clock = StatusClock::kHost);

  // The status for `fields`, received at `received_at_s` (host clock). The first SIP after
  // construction or reset() starts the odometry at its own 15-bit reading (0..1660 mm), as ARIA
  // does; later ones add the unwrapped change. Sonar numbers beyond the table are ignored (counted
  // in ignoredSonarEntries()); sonars missing from a SIP keep their last range.
  robot::RobotStatus update(const SipFields& fields, double received_at_s);
  void reset();
  std::uint64_t ignoredSonarEntries() const { return ignored_sonar_entries_; }

 private:
  robot::Pioneer1Params params_;
  bool have_previous_ = false;
  std::uint16_t previous_x_units_ = 0;
  std::uint16_t previous_y_units_ = 0;
  double x_mm_ = 0.0;
  double y_mm_ = 0.0;
  std::uint64_t cycle_ = 0;
  StatusClock clock_;
  double timer_origin_s_ = 0.0;  // host time of the first packet
  std::uint16_t previous_timer_ms_ = 0;
  std::uint64_t timer_elapsed_ms_ = 0;
  std::array<double, robot::kSonarCount> sonar_range_mm_{};
  std::uint64_t ignored_sonar_entries_ = 0;
};

}  // namespace speedy::hw
