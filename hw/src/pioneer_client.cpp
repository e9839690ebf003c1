#include "speedy/hw/pioneer_client.hpp"

#include <signal.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <thread>

#include "speedy/hw/host_clock.hpp"
#include "speedy/hw/shutdown_signal.hpp"

namespace speedy::hw {

namespace {

std::string formatMs(double seconds) {
  char text[32];
  std::snprintf(text, sizeof text, "%.0f ms", seconds * 1000.0);
  return text;
}

Deadline earlier(Deadline a, Deadline b) { return a < b ? a : b; }

}  // namespace

PioneerClient::PioneerClient(StreamFactory open_stream, std::string name,
                             PioneerClientConfig config)
    : open_stream_(std::move(open_stream)),
      name_(std::move(name)),
      config_(config),
      status_decoder_(config.params, config.status_clock) {}

PioneerClient::~PioneerClient() { shutdown(); }

ClientStats PioneerClient::stats() const {
  ClientStats stats = stats_;
  stats.decoder = decoder_.stats();
  return stats;
}

void PioneerClient::connect() { open(config_.handshake_timeout_s); }

void PioneerClient::open(double handshake_timeout_s) {
  if (shut_down_) throw ConnectError(name_ + ": the connection was shut down");
  connected_ = false;
  if (stream_) stream_->close();
  try {
    stream_ = open_stream_();
  } catch (const std::exception& error) {
    throw ConnectError(name_ + ": " + error.what());
  }
  if (!stream_) throw ConnectError(name_ + ": could not open the stream");
  stream_error_.clear();
  unsent_tail_.clear();
  decoder_ = PacketDecoder();
  status_decoder_.reset();
  unread_status_.reset();
  handshake(handshake_timeout_s);
  connected_ = true;
}

void PioneerClient::handshake(double timeout_s) {
  const Deadline overall = deadlineIn(timeout_s);
  int stage = 0;  // the SYNC packet being sent
  int tries = 0;
  bool synced = false;
  while (!synced && Clock::now() < overall) {
    if (shutdownRequested()) throw ConnectError(name_ + ": " + signalShutdown());
    ++tries;
    if (!writeRaw(encodeCommand(static_cast<std::uint8_t>(stage)))) {
      throw ConnectError(name_ + ": cannot send SYNC" + std::to_string(stage) + ": " +
                         stream_error_);
    }
    const Deadline reply_deadline = earlier(overall, deadlineIn(config_.sync_reply_timeout_s));
    bool advanced = false;
    bool robot_was_open = false;
    std::uint8_t buffer[256];
    while (!advanced && !robot_was_open && Clock::now() < reply_deadline) {
      const IoResult result = stream_->read(buffer, reply_deadline);
      if (result.broken()) throw ConnectError(name_ + ": during the handshake: " + result.error);
      for (const Packet& packet : decoder_.feed(std::span(buffer, result.bytes))) {
        if (isSip(packet)) {
          robot_was_open = true;
          break;
        }
        if (packet.type != stage) continue;
        if (stage == 2) {
          identity_ = parseSync2Reply(packet);
          synced = true;
        } else {
          ++stage;
        }
        advanced = true;
        break;
      }
    }
    if (robot_was_open) {
      // An earlier client left the robot open: close it, let the status packets in flight drain.
      writeRaw(encodeCommand(cmd::kClose));
      const Deadline drain = deadlineIn(0.3);
      while (Clock::now() < drain) {
        if (stream_->read(buffer, drain).broken()) break;
      }
      decoder_.reset();
      stage = 0;
    } else if (!advanced) {
      stage = 0;  // silence: start over from SYNC0, as ARIA does
    }
  }
  if (!synced) {
    throw ConnectError(name_ + ": no answer to SYNC" + std::to_string(stage) + " within " +
                       formatMs(timeout_s) + " (" + std::to_string(tries) +
                       " tries): check the robot is on, the cable, the port and the baud rate");
  }

  // OPEN, and an explicit STOP before anything can move the robot.
  stop_due_ = false;
  bool written = writeRaw(encodeCommand(cmd::kOpen)) && writeRaw(encodeCommand(cmd::kStop)) &&
                 writeRaw(encodeMotionCommand(robot::MotionCommand::enableMotors()));
  if (written && config_.max_vel_mm_s > 0.0) {
    written =
        writeRaw(encodeMotionCommand(robot::MotionCommand::maxVelocity(config_.max_vel_mm_s)));
  }
  if (written && config_.max_rot_vel_deg_s > 0.0) {
    written = writeRaw(
        encodeMotionCommand(robot::MotionCommand::maxRotVelocity(config_.max_rot_vel_deg_s)));
  }
  if (!written) throw ConnectError(name_ + ": cannot send OPEN: " + stream_error_);
  const Deadline first_status = deadlineIn(config_.first_status_timeout_s);
  while (!unread_status_ && Clock::now() < first_status) {
    if (!pump(first_status)) throw ConnectError(name_ + ": after OPEN: " + stream_error_);
  }
  if (!unread_status_) {
    throw ConnectError(name_ + ": robot '" + identity_.name +
                       "' answered the handshake but sent no " + "status packet within " +
                       formatMs(config_.first_status_timeout_s) + " of OPEN");
  }
  link_lost_ = false;
}

bool PioneerClient::writeRaw(const std::vector<std::uint8_t>& bytes) {
  if (!stream_ || !stream_->isOpen()) {
    if (stream_error_.empty()) stream_error_ = "stream closed";
    return false;
  }
  const Deadline deadline = deadlineIn(config_.write_timeout_s);
  if (!unsent_tail_.empty()) {
    // The rest of a packet cut by a blocked line goes first: the firmware reads its count's worth
    // of bytes, and would otherwise take them from the start of this packet.
    const IoResult tail = stream_->write(unsent_tail_, deadline);
    if (tail.broken()) {
      stream_error_ = tail.error;
      return false;
    }
    unsent_tail_.erase(unsent_tail_.begin(),
                       unsent_tail_.begin() + static_cast<std::ptrdiff_t>(tail.bytes));
    if (!unsent_tail_.empty()) return false;
    ++stats_.cut_packets_completed;
  }
  const IoResult result = stream_->write(bytes, deadline);
  if (result.broken()) {
    stream_error_ = result.error;
    return false;
  }
  if (!result.ok()) {
    // Timed out: the line is blocked. What did go out of the packet is completed before the next.
    if (result.bytes > 0) {
      unsent_tail_.assign(bytes.begin() + static_cast<std::ptrdiff_t>(result.bytes), bytes.end());
    }
    return false;
  }
  ++stats_.packets_sent;
  last_sent_s_ = hostClockS();
  return true;
}

bool PioneerClient::transmit(const std::vector<std::uint8_t>& bytes, bool is_stop) {
  // The firmware resumes its held setpoints on the next command after a watchdog stop, so after a
  // gap (or a recovery) anything but a STOP goes out behind one.
  if (!is_stop && (stop_due_ || hostClockS() - last_sent_s_ > config_.gap_stop_s)) {
    if (!writeRaw(encodeCommand(cmd::kStop))) return false;
    ++stats_.gap_stops_sent;
    stop_due_ = false;
  }
  if (!writeRaw(bytes)) return false;
  if (is_stop) stop_due_ = false;
  return true;
}

bool PioneerClient::pump(Deadline deadline) {
  if (!stream_ || !stream_->isOpen() || !stream_error_.empty()) {
    if (stream_error_.empty()) stream_error_ = "stream closed";
    return false;
  }
  std::uint8_t buffer[512];
  const IoResult result = stream_->read(buffer, deadline);
  if (result.broken()) {
    stream_error_ = result.error;
    return false;
  }
  // A packet is complete when the last of its bytes is in: the bytes of this read.
  const double received_at_s =
      result.received_at == Clock::time_point{} ? hostClockS() : toHostClockS(result.received_at);
  for (const Packet& packet : decoder_.feed(std::span(buffer, result.bytes))) {
    dispatch(packet, received_at_s);
  }
  return true;
}

void PioneerClient::dispatch(const Packet& packet, double received_at_s) {
  if (isSip(packet)) {
    const SipDecodeResult decoded = decodeSip(packet);
    if (!decoded.ok) {
      ++stats_.bad_statuses;
      return;
    }
    if (unread_status_) ++stats_.skipped_statuses;
    unread_status_ = status_decoder_.update(decoded.fields, received_at_s);
    last_status_s_ = received_at_s;
    status_clock_s_ = unread_status_->time_s;
    ++stats_.statuses;
    return;
  }
  if (packet.type == pkt::kSimStat) {
    const SimStatDecodeResult decoded = decodeSimStat(packet);
    if (decoded.ok) {
      latest_sim_stat_ = decoded.stat;
      ++sim_stats_received_;
    }
  }
  // Anything else (late SYNC echoes, configuration packets of other firmware) is not ours to use.
}

void PioneerClient::keepAlive() {
  if (link_lost_ || !stream_error_.empty()) return;
  if (hostClockS() - last_sent_s_ < config_.keepalive_period_s) return;
  if (transmit(encodeCommand(cmd::kPulse), false)) ++stats_.keepalives_sent;
}

void PioneerClient::declareLost(double now_s, const std::string& why) {
  link_lost_ = true;
  lost_since_s_ = now_s;
  lost_reason_ = why;
  ++stats_.link_losses;
  stop_due_ = true;
  writeRaw(
      encodeCommand(cmd::kStop));  // may well not arrive; the firmware watchdog is the backstop
}

bool PioneerClient::tryReconnect() {
  const double now_s = hostClockS();
  if (now_s - last_reconnect_attempt_s_ < config_.reconnect_after_s) return false;
  last_reconnect_attempt_s_ = now_s;
  try {
    open(std::min(config_.reconnect_timeout_s, config_.handshake_timeout_s));
  } catch (const ConnectError& error) {
    connected_ = true;  // still our session: nextStatus() keeps reporting the loss and retrying
    lost_reason_ = std::string("reconnect failed: ") + error.what();
    return false;
  }
  ++stats_.reconnects;
  link_lost_ = false;
  return true;
}

std::string PioneerClient::signalShutdown() {
  const int signal_number = shutdownSignal();
  shutdown();
  return std::string(signal_number == SIGTERM ? "SIGTERM" : "SIGINT") +
         " received: robot stopped, motors disabled, connection closed";
}

robot::StatusUpdate PioneerClient::failure(std::string error) const {
  robot::StatusUpdate update;
  update.ok = false;
  update.error = std::move(error);
  return update;
}

robot::StatusUpdate PioneerClient::nextStatus() {
  if (shutdownRequested()) return failure(name_ + ": " + signalShutdown());
  if (shut_down_) return failure(name_ + ": connection closed");
  if (!connected_) return failure(name_ + ": not connected (call connect() first)");

  const double start_s = hostClockS();
  const Deadline deadline = link_lost_ ? deadlineIn(config_.lost_wait_s)
                                       : deadlineIn(last_status_s_ + config_.link_loss_s - start_s);
  bool drained = false;  // after the deadline, what already sits in the buffers is read once
  while (true) {
    keepAlive();
    if (unread_status_) {
      if (link_lost_) {
        // Status packets are back. Whatever the firmware holds, stop first.
        link_lost_ = false;
        ++stats_.link_recoveries;
        stop_due_ = true;
        transmit(encodeCommand(cmd::kStop), true);
      }
      robot::StatusUpdate update;
      update.ok = true;
      update.status = *unread_status_;
      unread_status_.reset();
      return update;
    }
    if (shutdownRequested()) return failure(name_ + ": " + signalShutdown());
    if (stream_error_.empty() && Clock::now() >= deadline && !drained) {
      drained = true;
      pump(Clock::now());
      continue;
    }
    if (!stream_error_.empty() || Clock::now() >= deadline) {
      const double now_s = hostClockS();
      const std::string why =
          !stream_error_.empty() ? stream_error_
                                 : "no valid status packet for " + formatMs(now_s - last_status_s_);
      if (!link_lost_) {
        declareLost(now_s, why);
        return failure(name_ + ": link lost: " + why + "; STOP sent");
      }
      if (now_s - lost_since_s_ >= config_.reconnect_after_s && tryReconnect()) continue;
      if (!stream_error_.empty() && Clock::now() < deadline) {
        // A broken stream fails at once; pace the calls at lost_wait_s each.
        std::this_thread::sleep_until(deadline);
      }
      char lost_for[32];
      std::snprintf(lost_for, sizeof lost_for, "%.1f s", hostClockS() - lost_since_s_);
      return failure(name_ + ": link lost for " + lost_for + ": " + lost_reason_);
    }
    // Wake for keep-alives even when the deadline is far.
    pump(earlier(deadline, deadlineIn(config_.keepalive_period_s)));
  }
}

void PioneerClient::send(const robot::MotionCommand& command) {
  if (shutdownRequested()) {
    signalShutdown();
    return;
  }
  if (shut_down_ || !connected_) return;
  robot::MotionCommand effective = command;
  if (!robot::isAcceptable(command)) {
    ++stats_.refused_commands;
    effective = robot::MotionCommand::stop();
  }
  if (link_lost_ || !stream_error_.empty()) effective = robot::MotionCommand::stop();
  transmit(encodeMotionCommand(effective), effective.kind == robot::CommandKind::kStop);
}

void PioneerClient::shutdown() {
  if (shut_down_) return;
  shut_down_ = true;
  if (stream_ && stream_->isOpen() && connected_) {
    writeRaw(encodeCommand(cmd::kStop));
    writeRaw(encodeMotionCommand(robot::MotionCommand::disableMotors()));
    writeRaw(encodeCommand(cmd::kClose));
  }
  if (stream_) stream_->close();
  connected_ = false;
}

std::optional<SimStat> PioneerClient::querySimStat(double timeout_s) {
  if (shut_down_ || !connected_ || !stream_error_.empty()) return std::nullopt;
  const std::uint64_t before = sim_stats_received_;
  if (!transmit(encodeSimStatRequest(1), false)) return std::nullopt;
  const Deadline deadline = deadlineIn(timeout_s);
  while (sim_stats_received_ == before && Clock::now() < deadline) {
    if (!pump(deadline)) return std::nullopt;
  }
  if (sim_stats_received_ == before) return std::nullopt;
  return latest_sim_stat_;
}

bool PioneerClient::simSetPose(const robot::Pose2D& pose) {
  if (shut_down_ || !connected_) return false;
  return transmit(encodeSimSetPose(pose), false);
}

bool PioneerClient::simReset() {
  if (shut_down_ || !connected_) return false;
  return transmit(encodeSimReset(), false);
}

bool PioneerClient::simExit(int exit_code) {
  if (shut_down_ || !connected_) return false;
  return transmit(encodeSimExit(exit_code), false);
}

}  // namespace speedy::hw
