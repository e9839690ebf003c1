#include "speedy/robot/motion_command.hpp"

#include <cmath>
#include <cstdio>

namespace speedy::robot {

namespace {

const char* commandName(CommandKind kind) {
  switch (kind) {
    case CommandKind::kVelocity: return "VEL";
    case CommandKind::kHeading: return "HEAD";
    case CommandKind::kDeltaHeading: return "DHEAD";
    case CommandKind::kRotVelocity: return "RVEL";
    case CommandKind::kSetMaxVelocity: return "SETV";
    case CommandKind::kSetMaxRotVelocity: return "SETRV";
    case CommandKind::kStop: return "STOP";
    case CommandKind::kEnableMotors: return "ENABLE 1";
    case CommandKind::kDisableMotors: return "ENABLE 0";
    case CommandKind::kPulse: return "PULSE";
  }
  return "?";
}

bool hasValue(CommandKind kind) {
  switch (kind) {
    case CommandKind::kStop:
    case CommandKind::kEnableMotors:
    case CommandKind::kDisableMotors:
    case CommandKind::kPulse: return false;
    default: return true;
  }
}

}  // namespace

std::string describe(const MotionCommand& command) {
  if (!hasValue(command.kind)) return commandName(command.kind);
  char text[64];
  std::snprintf(text, sizeof text, "%s %g", commandName(command.kind), command.value);
  return text;
}

bool isAcceptable(const MotionCommand& command) {
  if (!hasValue(command.kind)) return true;
  if (!std::isfinite(command.value)) return false;
  // Protocol arguments are a sign plus a 16-bit magnitude; limits must be positive.
  if (std::abs(command.value) > 32767.0) return false;
  if ((command.kind == CommandKind::kSetMaxVelocity ||
       command.kind == CommandKind::kSetMaxRotVelocity) &&
      command.value < 0.0) {
    return false;
  }
  return true;
}

}  // namespace speedy::robot
