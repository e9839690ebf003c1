#include "speedy/hw/pioneer_server.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <exception>
#include <thread>

#include "speedy/hw/sim_stat.hpp"
#include "speedy/hw/sip.hpp"

namespace speedy::hw {

struct PioneerServer::Session {
  enum class State { kWaitSync0, kWaitSync1, kWaitSync2, kSynced, kOpen };
  std::unique_ptr<ByteStream> stream;
  bool permanent = false;
  State state = State::kWaitSync0;
  PacketDecoder decoder;
  int sim_stat_mode = 0;  // 2: a SIMSTAT before every SIP
  bool broken = false;
  std::uint64_t counted_rejections = 0;
  // Whole packets not yet written; the first may be partly out (`head_written` bytes of it).
  std::deque<std::vector<std::uint8_t>> queue;
  // Lockstep: a command came after the last status packet it was sent.
  bool answered = false;
  std::size_t head_written = 0;
  std::size_t queued_bytes = 0;
};

PioneerServer::PioneerServer(SimulatedPioneer& robot, PioneerServerConfig config)
    : robot_(robot), config_(std::move(config)) {}

PioneerServer::~PioneerServer() = default;

void PioneerServer::log(const std::string& line) const {
  if (config_.log) config_.log(line);
}

void PioneerServer::addLine(std::unique_ptr<ByteStream> line) {
  auto session = std::make_unique<Session>();
  session->stream = std::move(line);
  session->permanent = true;
  sessions_.push_back(std::move(session));
}

void PioneerServer::addListener(std::unique_ptr<TcpListener> listener) {
  listeners_.push_back(std::move(listener));
}

ServerStats PioneerServer::stats() const {
  std::lock_guard lock(stats_mutex_);
  return stats_;
}

int PioneerServer::openSessions() const {
  std::lock_guard lock(stats_mutex_);
  return open_sessions_;
}

int PioneerServer::run(const std::atomic<bool>& stop) {
  while (!stop.load() && !exit_requested_.load()) runCycle();
  return exit_code_.load();
}

void PioneerServer::runCycle() {
  const auto cycle_start = Clock::now();
  if (config_.lockstep) {
    serveUntilAnswered(cycle_start + std::chrono::duration_cast<Clock::duration>(
                                         std::chrono::duration<double>(config_.lockstep_wait_s)));
  } else if (config_.speed_factor > 0.0) {
    const auto period = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(config_.params.status_cycle_s / config_.speed_factor));
    if (!pacing_started_ || cycle_start > next_cycle_ + period) {
      // First cycle, or we fell more than a cycle behind (a stalled machine): do not burst to catch up.
      next_cycle_ = cycle_start + period;
      pacing_started_ = true;
    }
    serveUntil(next_cycle_);
    next_cycle_ += period;
  } else {
    serveUntil(Clock::now());
  }
  if (exit_requested_.load()) return;

  std::vector<std::uint8_t> sip;
  try {
    const robot::RobotStatus status = robot_.advanceToNextStatus();
    sip = encodeSip(sipFromStatus(status, robot_.timeS(), config_.params));
  } catch (const std::exception& error) {
    // Whatever a client made of the robot, the emulator goes on: back to the start pose.
    log(std::string("simulation step failed: ") + error.what() + "; robot reset to its start pose");
    robot_.reset();
    cycles_since_reset_ = 0;
    std::lock_guard lock(stats_mutex_);
    ++stats_.simulation_failures;
    return;
  }
  ++cycles_since_reset_;
  std::uint64_t sent = 0;
  for (auto& session : sessions_) {
    if (session->broken || session->state != Session::State::kOpen) continue;
    try {
      if (session->sim_stat_mode == 2) sendSimStat(*session);
      sendTo(*session, sip);
      session->answered = false;
      ++sent;
    } catch (const std::exception& error) {
      fail(*session, std::string("status cycle failed: ") + error.what());
      std::lock_guard lock(stats_mutex_);
      ++stats_.sessions_failed;
    }
  }
  std::lock_guard lock(stats_mutex_);
  ++stats_.cycles;
  stats_.statuses_sent += sent;
  stats_.last_cycle_real_s = std::chrono::duration<double>(Clock::now() - cycle_start).count();
}

void PioneerServer::serveUntil(Deadline deadline) {
  while (true) {
    const bool busy = serveOnce();
    if (exit_requested_.load()) return;
    const auto now = Clock::now();
    if (now >= deadline) return;
    // Nothing arrived: nap briefly. 1 ms bounds the added latency well below a status cycle.
    if (!busy)
      std::this_thread::sleep_for(
          std::min<Clock::duration>(deadline - now, std::chrono::milliseconds(1)));
  }
}

void PioneerServer::serveUntilAnswered(Deadline deadline) {
  const auto waiting = [this] {
    return std::any_of(sessions_.begin(), sessions_.end(), [](const auto& session) {
      return !session->broken && session->state == Session::State::kOpen && !session->answered;
    });
  };
  while (true) {
    const bool busy = serveOnce();
    if (exit_requested_.load()) return;
    const bool someone_open = std::any_of(sessions_.begin(), sessions_.end(), [](const auto& s) {
      return !s->broken && s->state == Session::State::kOpen;
    });
    if (someone_open && !waiting()) return;
    const auto now = Clock::now();
    if (now >= deadline) {
      if (someone_open) {
        std::lock_guard lock(stats_mutex_);
        ++stats_.lockstep_waits_expired;
      }
      return;
    }
    // Nothing arrived: wait briefly for the answer (the client's computation).
    if (!busy) {
      std::this_thread::sleep_for(
          std::min<Clock::duration>(deadline - now, std::chrono::microseconds(200)));
    }
  }
}

void PioneerServer::acceptSessions() {
  for (auto& listener : listeners_) {
    while (auto stream = listener->accept(Clock::now())) {
      const auto tcp_sessions =
          std::count_if(sessions_.begin(), sessions_.end(),
                        [](const auto& s) { return !s->permanent && !s->broken; });
      if (tcp_sessions >= config_.max_sessions) {
        log(stream->describe() + ": refused: already " + std::to_string(tcp_sessions) +
            " sessions (at most " + std::to_string(config_.max_sessions) + ")");
        std::lock_guard lock(stats_mutex_);
        ++stats_.sessions_refused;
        continue;  // the stream closes here
      }
      log(stream->describe() + ": connected");
      auto session = std::make_unique<Session>();
      session->stream = std::move(stream);
      sessions_.push_back(std::move(session));
    }
  }
}

bool PioneerServer::serveOnce() {
  bool busy = false;
  const std::size_t sessions_before = sessions_.size();
  acceptSessions();
  busy = sessions_.size() != sessions_before;
  std::uint8_t buffer[512];
  for (std::size_t index = 0; index < sessions_.size() && !exit_requested_.load(); ++index) {
    Session& session = *sessions_[index];
    if (session.broken) continue;
    if (!session.queue.empty()) flush(session);
    if (session.broken) continue;
    const IoResult result = session.stream->read(buffer, Clock::now());
    if (result.broken()) {
      log(session.stream->describe() + ": " + result.error);
      session.broken = true;
      continue;
    }
    if (result.bytes == 0) continue;
    busy = true;
    try {
      for (const Packet& packet : session.decoder.feed(std::span(buffer, result.bytes))) {
        handle(session, packet);
        if (session.broken) break;
      }
    } catch (const std::exception& error) {
      fail(session, std::string("a packet made the server fail: ") + error.what());
      std::lock_guard lock(stats_mutex_);
      ++stats_.sessions_failed;
      continue;
    }
    const std::uint64_t rejected = session.decoder.stats().rejected();
    if (rejected != session.counted_rejections) {
      std::lock_guard lock(stats_mutex_);
      stats_.rejected_packets += rejected - session.counted_rejections;
      session.counted_rejections = rejected;
    }
  }
  // Closed connections leave; their robot keeps its setpoints until the watchdog stops it.
  const auto closed = std::remove_if(sessions_.begin(), sessions_.end(), [](const auto& session) {
    return session->broken && !session->permanent;
  });
  sessions_.erase(closed, sessions_.end());
  int open = 0;
  for (const auto& session : sessions_) {
    open += (!session->broken && session->state == Session::State::kOpen) ? 1 : 0;
  }
  std::lock_guard lock(stats_mutex_);
  open_sessions_ = open;
  return busy;
}

void PioneerServer::sendTo(Session& session, const std::vector<std::uint8_t>& bytes) {
  if (session.broken) return;
  const auto overfull = [&] {
    return session.queued_bytes + bytes.size() > config_.max_queued_bytes;
  };
  if (overfull() && !session.permanent) {
    {
      std::lock_guard lock(stats_mutex_);
      ++stats_.sessions_stalled;
    }
    fail(session,
         "not reading: " + std::to_string(session.queued_bytes) + " bytes waiting; session closed");
    return;
  }
  if (overfull()) {
    // Nobody reads the line: drop the oldest whole packets, never the one partly out.
    const std::size_t first_droppable = session.head_written > 0 ? 1 : 0;
    std::uint64_t dropped = 0;
    while (overfull() && session.queue.size() > first_droppable) {
      const auto oldest = session.queue.begin() + static_cast<std::ptrdiff_t>(first_droppable);
      session.queued_bytes -= oldest->size();
      session.queue.erase(oldest);
      ++dropped;
    }
    const bool drop_this = overfull();
    std::lock_guard lock(stats_mutex_);
    stats_.packets_dropped += dropped + (drop_this ? 1 : 0);
    if (drop_this) return;
  }
  session.queue.push_back(bytes);
  session.queued_bytes += bytes.size();
  flush(session);
}

void PioneerServer::flush(Session& session) {
  while (!session.queue.empty() && !session.broken) {
    const std::vector<std::uint8_t>& head = session.queue.front();
    const auto rest = std::span(head).subspan(session.head_written);
    const IoResult result = session.stream->write(rest, Clock::now());
    if (result.broken()) {
      log(session.stream->describe() + ": " + result.error);
      session.broken = true;
      return;
    }
    session.head_written += result.bytes;
    session.queued_bytes -= result.bytes;
    if (session.head_written < head.size()) return;  // the line is full for now
    session.queue.pop_front();
    session.head_written = 0;
  }
}

void PioneerServer::fail(Session& session, const std::string& why) {
  log(session.stream->describe() + ": " + why);
  if (session.permanent) {
    // The line stays (it is the robot's serial port): it starts over from the handshake.
    session.state = Session::State::kWaitSync0;
    session.sim_stat_mode = 0;
    session.decoder.reset();
    return;
  }
  session.broken = true;
}

void PioneerServer::sendSimStat(Session& session) {
  SimStat stat;
  stat.sim_interval_ms =
      static_cast<std::uint16_t>(std::lround(config_.params.status_cycle_s * 1000.0));
  stat.real_interval_ms =
      config_.speed_factor > 0.0
          ? static_cast<std::uint16_t>(
                std::min(65535.0, std::round(stat.sim_interval_ms / config_.speed_factor)))
          : 0;
  {
    std::lock_guard lock(stats_mutex_);
    stat.last_interval_ms = static_cast<std::uint16_t>(
        std::min(65535.0, std::round(stats_.last_cycle_real_s * 1000.0)));
    ++stats_.sim_stats_sent;
  }
  stat.true_pose = robot_.truePose();
  stat.sim_time_s = robot_.timeS();
  stat.sim_cycles = static_cast<std::uint32_t>(cycles_since_reset_);
  sendTo(session, encodeSimStat(stat));
}

void PioneerServer::handleSimCommand(Session& session, const Packet& packet) {
  std::string error;
  switch (packet.type) {
    case cmd::kSimSetPose:
      if (const auto pose = decodeSimSetPose(packet, &error)) {
        robot_.setPose(*pose);
        return;
      }
      break;
    case cmd::kSimReset:
      robot_.reset();
      cycles_since_reset_ = 0;
      return;
    case cmd::kSimStat: {
      const CommandArgument argument = decodeArgument(packet);
      const int mode = argument.kind == CommandArgument::Kind::kInteger ? argument.integer : 1;
      if (mode == 0 || mode == 2) session.sim_stat_mode = mode;
      if (mode != 0) sendSimStat(session);
      return;
    }
    case cmd::kSimExit: {
      const CommandArgument argument = decodeArgument(packet);
      exit_code_ = argument.kind == CommandArgument::Kind::kInteger ? argument.integer : 0;
      exit_requested_ = true;
      log(session.stream->describe() + ": SIM_EXIT " + std::to_string(exit_code_.load()));
      return;
    }
    default: break;
  }
  std::lock_guard lock(stats_mutex_);
  ++stats_.malformed_commands;
  if (!error.empty()) log(session.stream->describe() + ": " + error);
}

void PioneerServer::handle(Session& session, const Packet& packet) {
  using State = Session::State;
  {
    std::lock_guard lock(stats_mutex_);
    ++stats_.commands_received;
  }
  if (packet.type == cmd::kSimSetPose || packet.type == cmd::kSimReset ||
      packet.type == cmd::kSimStat || packet.type == cmd::kSimExit) {
    handleSimCommand(session, packet);
    return;
  }

  if (session.state != State::kOpen) {
    // The handshake; numbers 0..2 are SYNC0..2 here, OPEN/CLOSE once synced.
    switch (packet.type) {
      case cmd::kSync0:
        sendTo(session, encodePacket(pkt::kSync0));
        session.state = State::kWaitSync1;
        return;
      case cmd::kSync1:
        if (session.state == State::kWaitSync1) {
          sendTo(session, encodePacket(pkt::kSync1));
          session.state = State::kWaitSync2;
        } else if (session.state == State::kSynced) {
          session.state = State::kOpen;
          session.sim_stat_mode = 0;
          log(session.stream->describe() + ": OPEN");
          std::lock_guard lock(stats_mutex_);
          ++stats_.sessions_opened;
        }
        return;
      case cmd::kSync2:
        if (session.state == State::kWaitSync2) {
          sendTo(session, encodeSync2Reply(config_.identity));
          session.state = State::kSynced;
        } else if (session.state == State::kSynced) {
          session.state = State::kWaitSync0;  // CLOSE before OPEN
        }
        return;
      default:
        // Commands before OPEN are ignored, as the firmware does.
        return;
    }
  }

  switch (packet.type) {
    case cmd::kOpen: return;
    case cmd::kClose:
      robot_.apply(robot::MotionCommand::stop());
      session.state = State::kWaitSync0;
      session.sim_stat_mode = 0;
      log(session.stream->describe() + ": CLOSE");
      return;
    case cmd::kEStop: robot_.apply(robot::MotionCommand::stop()); return;
    default: break;
  }
  std::string error;
  if (const auto command = decodeMotionCommand(packet, &error)) {
    session.answered = true;
    robot_.apply(*command);
    std::lock_guard lock(stats_mutex_);
    ++stats_.motion_commands;
    return;
  }
  std::lock_guard lock(stats_mutex_);
  if (error.empty()) {
    ++stats_.unsupported_commands;
  } else {
    ++stats_.malformed_commands;
  }
}

}  // namespace speedy::hw
