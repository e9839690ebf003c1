#pragma once
// The Pioneer client commands and the connection packets (SPEC section 5): command numbers, the
// encoding of robot::MotionCommand as packets and back, and the SYNC2 identity reply.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "speedy/hw/packet_codec.hpp"
#include "speedy/robot/motion_command.hpp"

namespace speedy::hw {

// Client command numbers. SYNC0..2 share numbers 0..2 with PULSE, OPEN and CLOSE: which one is meant
// depends on whether the connection handshake has finished.
namespace cmd {
inline constexpr std::uint8_t kSync0 = 0;
inline constexpr std::uint8_t kSync1 = 1;
inline constexpr std::uint8_t kSync2 = 2;
inline constexpr std::uint8_t kPulse = 0;
inline constexpr std::uint8_t kOpen = 1;
inline constexpr std::uint8_t kClose = 2;
inline constexpr std::uint8_t kPolling = 3;
inline constexpr std::uint8_t kEnable = 4;
inline constexpr std::uint8_t kSetA = 5;
inline constexpr std::uint8_t kSetV = 6;
inline constexpr std::uint8_t kSetO = 7;
inline constexpr std::uint8_t kMove = 8;
inline constexpr std::uint8_t kSetRv = 10;
inline constexpr std::uint8_t kVel = 11;
inline constexpr std::uint8_t kHead = 12;
inline constexpr std::uint8_t kDHead = 13;
inline constexpr std::uint8_t kRVel = 21;
inline constexpr std::uint8_t kStop = 29;
inline constexpr std::uint8_t kEStop = 55;
// Simulator-only (MobileSim's numbers).
inline constexpr std::uint8_t kSimSetPose = 224;
inline constexpr std::uint8_t kSimReset = 225;
inline constexpr std::uint8_t kSimStat = 237;
inline constexpr std::uint8_t kSimExit = 239;
}  // namespace cmd

// Robot-to-client packet types.
namespace pkt {
inline constexpr std::uint8_t kSync0 = 0;
inline constexpr std::uint8_t kSync1 = 1;
inline constexpr std::uint8_t kSync2 = 2;  // carries the identity strings
inline constexpr std::uint8_t kSipStopped = 0x32;
inline constexpr std::uint8_t kSipMoving = 0x33;
inline constexpr std::uint8_t kSimStat = 0x62;
}  // namespace pkt

inline bool isSip(const Packet& packet) {
  return packet.type == pkt::kSipStopped || packet.type == pkt::kSipMoving;
}

// The wire bytes of a motion command. Values are rounded to whole protocol units (mm/s, degrees,
// deg/s); HEAD is wrapped to (-180, 180]. The command must be robot::isAcceptable(); otherwise this
// throws std::invalid_argument (the client refuses such commands before they get here).
std::vector<std::uint8_t> encodeMotionCommand(const robot::MotionCommand& command);

// The motion command a received packet asks for (VEL, HEAD, DHEAD, RVEL, SETV, SETRV, STOP, ENABLE,
// PULSE), or nullopt for any other command number or a malformed argument (`error` then says why,
// except for other command numbers, which are not errors). Only valid once the connection is open,
// when command 0 is PULSE.
std::optional<robot::MotionCommand> decodeMotionCommand(const Packet& packet, std::string* error);

// The SYNC2 reply's three NUL-terminated strings.
struct RobotIdentity {
  std::string name;         // "Speedy"
  std::string robot_class;  // "Pioneer"
  std::string subclass;     // "pion1m"
};
std::vector<std::uint8_t> encodeSync2Reply(const RobotIdentity& identity);
// Missing strings come back empty; a missing final NUL ends the string at the packet end.
RobotIdentity parseSync2Reply(const Packet& packet);

}  // namespace speedy::hw
