#pragma once
// The robot side of the Pioneer protocol over byte streams, in front of a SimulatedPioneer: the
// protocol emulator behind `speedy emulate`, as MobileSim is for ARIA programs.
//
// Per connection: SYNC0/1/2 echoed (SYNC2 with name, class, subclass), OPEN starts status packets,
// CLOSE stops them. Open connections get a SIP every status cycle (100 ms of simulated time), paced to
// real time times the speed factor. Motion commands (VEL, HEAD, DHEAD, RVEL, SETV, SETRV, STOP,
// ENABLE, PULSE) go to the simulated robot at once; SIM_SET_POSE, SIM_RESET, SIM_STAT (see
// sim_stat.hpp) and SIM_EXIT are answered in any state. A client that vanishes without CLOSE is not
// stopped by the server: the firmware's 2 s watchdog does it, as on the robot.
//
// One session cannot hurt the others: at most `max_sessions` TCP connections at once (more are
// closed at once, with a log line); writes never wait, each session has its own queue of whole
// packets, so a client that stops reading cannot slow the status cycle of the others (a TCP session
// whose queue passes `max_queued_bytes` is closed; a permanent line, such as the pseudo-terminal
// without a reader, drops its oldest whole packets instead, so no packet is ever cut); and anything
// a session's packet makes throw (a SIM_SET_POSE nothing can encode...) closes that session with
// the reason logged, never the emulator.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "speedy/hw/byte_stream.hpp"
#include "speedy/hw/packet_codec.hpp"
#include "speedy/hw/pioneer_protocol.hpp"
#include "speedy/hw/simulated_pioneer.hpp"
#include "speedy/hw/tcp_stream.hpp"
#include "speedy/robot/pioneer1.hpp"

namespace speedy::hw {

struct PioneerServerConfig {
  RobotIdentity identity{"Speedy", "Pioneer", "pion1m"};
  robot::Pioneer1Params params = robot::pioneer1();
  // Simulated seconds per real second; 0 runs unpaced (as fast as the machine goes).
  double speed_factor = 1.0;
  // Lockstep (speed_factor is then not read): the next status cycle starts as soon as every open
  // session has answered the last status packet with a command (any motion command or PULSE, as
  // ARIA's cycle sends after each packet it reads), or after `lockstep_wait_s` of real time when
  // one has not (ARIA sends nothing in a cycle whose commands did not change; nobody connected).
  // The simulation then runs as fast as its clients compute.
  bool lockstep = false;
  // One status cycle of real time: a client that does not answer runs the robot no slower than
  // real time.
  double lockstep_wait_s = 0.1;
  // TCP connections served at once.
  int max_sessions = 8;
  // Unsent bytes a session may hold (about 40 s of status packets).
  std::size_t max_queued_bytes = 16 * 1024;
  // Connection events, one line each ("tcp:127.0.0.1:40112: SYNC done, robot Speedy"). May be empty.
  std::function<void(const std::string&)> log;
};

struct ServerStats {
  std::uint64_t cycles = 0;  // status cycles simulated
  std::uint64_t statuses_sent = 0;
  std::uint64_t commands_received = 0;  // valid packets from clients
  std::uint64_t motion_commands = 0;    // of which applied to the robot
  std::uint64_t unsupported_commands = 0;
  std::uint64_t malformed_commands = 0;
  std::uint64_t sessions_opened = 0;  // OPENs
  std::uint64_t sim_stats_sent = 0;
  std::uint64_t rejected_packets = 0;        // bad count or checksum, all connections
  std::uint64_t sessions_refused = 0;        // connections beyond max_sessions
  std::uint64_t sessions_failed = 0;         // closed because their packets made the server throw
  std::uint64_t sessions_stalled = 0;        // closed because they stopped reading
  std::uint64_t packets_dropped = 0;         // whole packets a permanent line could not take
  std::uint64_t simulation_failures = 0;     // status cycles whose simulation step threw
  std::uint64_t lockstep_waits_expired = 0;  // lockstep cycles that began without every answer
  double last_cycle_real_s = 0.0;            // real time the last status cycle took
};

class PioneerServer {
 public:
  PioneerServer(SimulatedPioneer& robot, PioneerServerConfig config = {});
  ~PioneerServer();
  PioneerServer(const PioneerServer&) = delete;
  PioneerServer& operator=(const PioneerServer&) = delete;

  // A line that stays for the server's life (the pseudo-terminal master, or a test stream).
  void addLine(std::unique_ptr<ByteStream> line);
  // A listener; every accepted connection is served until it closes.
  void addListener(std::unique_ptr<TcpListener> listener);

  // Serves until `stop` becomes true or a client sends SIM_EXIT. Returns the SIM_EXIT code, else 0.
  int run(const std::atomic<bool>& stop);

  // One status cycle: serves input until the cycle's paced end, advances the simulation one cycle and
  // sends the status to every open connection. run() is this in a loop.
  void runCycle();

  bool exitRequested() const { return exit_requested_.load(); }
  int exitCode() const { return exit_code_.load(); }
  // Thread-safe.
  ServerStats stats() const;
  // Open connections right now. Thread-safe.
  int openSessions() const;

 private:
  struct Session;
  void serveUntil(Deadline deadline);
  // Lockstep: serves input until every open session has answered the last status, or `deadline`.
  void serveUntilAnswered(Deadline deadline);
  bool serveOnce();
  void handle(Session& session, const Packet& packet);
  void handleSimCommand(Session& session, const Packet& packet);
  void sendTo(Session& session, const std::vector<std::uint8_t>& bytes);
  // Writes what the session's queue holds, as far as the line takes it without waiting.
  void flush(Session& session);
  // Ends a session because of `why` (logged); a permanent line stays but is reset to unsynced.
  void fail(Session& session, const std::string& why);
  void acceptSessions();
  void sendSimStat(Session& session);
  void log(const std::string& line) const;

  SimulatedPioneer& robot_;
  PioneerServerConfig config_;
  std::vector<std::unique_ptr<TcpListener>> listeners_;
  std::vector<std::unique_ptr<Session>> sessions_;
  std::atomic<bool> exit_requested_{false};
  std::atomic<int> exit_code_{0};
  Deadline next_cycle_{};
  bool pacing_started_ = false;
  std::uint64_t cycles_since_reset_ = 0;
  mutable std::mutex stats_mutex_;
  ServerStats stats_;
  int open_sessions_ = 0;
};

}  // namespace speedy::hw
