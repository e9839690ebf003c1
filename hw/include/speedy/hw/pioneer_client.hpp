#pragma once
// The Pioneer 1 driven over its packet protocol, as a robot::RobotBase: the controller cannot tell it
// from the simulator. The byte stream is a serial port (the real robot), a TCP socket (MobileSim,
// `speedy emulate`) or anything else a StreamFactory opens.
//
// Safety rules, all enforced here rather than left to the caller:
// - every read has a deadline; nothing blocks for longer than the link-loss period;
// - the link is declared lost after `link_loss_s` (500 ms) without a valid status packet: nextStatus()
//   returns ok=false with the reason, and a STOP is attempted;
// - keep-alives (PULSE) are sent only from nextStatus() and send(), i.e. only while the controller is
//   alive; there is no background thread, so a hung controller lets the firmware watchdog stop the
//   robot;
// - no cut packet goes out: a write a signal interrupts is resumed, and the rest of a packet a
//   blocked line cut is written before the next one (the firmware would take the next packet's
//   first bytes for the missing ones and lose it, perhaps a STOP);
// - a status is dated when it reached the host (the socket's receive stamp on TCP), not when
//   nextStatus() read it out of a backlog, so a late controller sees how old it is;
// - the first command after a gap in transmission (more than `gap_stop_s`), after the link comes
//   back and after a reconnect is an explicit STOP, because the firmware resumes its last setpoints
//   on the next command after a watchdog stop;
// - commands that are not robot::isAcceptable() (non-finite, out of range) are refused and a STOP is
//   sent instead;
// - on shutdown(), destruction, SIGINT/SIGTERM (see shutdown_signal.hpp) and unrecoverable errors:
//   STOP, ENABLE 0, CLOSE.
// Not thread-safe: one controller thread calls it.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "speedy/hw/byte_stream.hpp"
#include "speedy/hw/packet_codec.hpp"
#include "speedy/hw/pioneer_protocol.hpp"
#include "speedy/hw/sim_stat.hpp"
#include "speedy/hw/sip.hpp"
#include "speedy/robot/pioneer1.hpp"
#include "speedy/robot/robot_base.hpp"

namespace speedy::hw {

// Opens the byte stream to the robot, afresh on every call (connect and each reconnect). Throws
// std::runtime_error when it cannot.
using StreamFactory = std::function<std::unique_ptr<ByteStream>()>;

// The robot did not answer the handshake, or the stream could not be opened.
class ConnectError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct PioneerClientConfig {
  robot::Pioneer1Params params = robot::pioneer1();
  double sync_reply_timeout_s = 0.5;    // wait for each SYNC echo before starting over
  double handshake_timeout_s = 5.0;     // the whole SYNC0/1/2 exchange
  double first_status_timeout_s = 1.5;  // OPEN to the first status packet
  double link_loss_s = 0.5;             // no valid status packet this long: link lost
  double keepalive_period_s = 0.5;      // PULSE when nothing else was sent this long
  double gap_stop_s = 1.0;              // nothing sent this long: STOP before the next command
  double lost_wait_s = 0.1;          // how long nextStatus() waits per call while the link is lost
  double reconnect_after_s = 2.0;    // lost this long: reopen the stream and redo the handshake
  double reconnect_timeout_s = 1.0;  // the handshake of a reconnect attempt (nextStatus blocks)
  double write_timeout_s = 0.25;     // per packet
  // SETV / SETRV sent after OPEN; 0 leaves the firmware's limits alone.
  double max_vel_mm_s = 0.0;
  double max_rot_vel_deg_s = 0.0;
  // The clock of RobotStatus::time_s (link health is always judged on the host clock).
  StatusClock status_clock = StatusClock::kHost;
};

struct ClientStats {
  std::uint64_t statuses = 0;          // valid status packets received
  std::uint64_t skipped_statuses = 0;  // superseded before nextStatus() asked for them
  std::uint64_t bad_statuses = 0;      // framed correctly but undecodable as a SIP
  std::uint64_t packets_sent = 0;
  std::uint64_t keepalives_sent = 0;
  std::uint64_t gap_stops_sent = 0;    // STOPs inserted before a command after a gap
  std::uint64_t refused_commands = 0;  // not isAcceptable(): replaced by STOP
  std::uint64_t link_losses = 0;
  std::uint64_t link_recoveries = 0;
  std::uint64_t reconnects = 0;             // successful re-handshakes
  std::uint64_t cut_packets_completed = 0;  // packets a blocked line cut, finished later
  DecoderStats decoder;                     // of the current stream
};

class PioneerClient : public robot::RobotBase {
 public:
  // `name` is what name() reports ("serial:/dev/ttyUSB0"). Does not open anything yet.
  PioneerClient(StreamFactory open_stream, std::string name, PioneerClientConfig config = {});
  ~PioneerClient() override;
  PioneerClient(const PioneerClient&) = delete;
  PioneerClient& operator=(const PioneerClient&) = delete;

  // Opens the stream, runs SYNC0/1/2 (retrying from SYNC0 on silence; if the robot is still open
  // from an earlier client it sends CLOSE first, as ARIA does), then OPEN, STOP, ENABLE 1, SETV and
  // SETRV, and waits for the first status packet. Throws ConnectError saying what failed.
  void connect();

  // The next status packet: returns as soon as one arrives (the newest, if several are waiting).
  // ok=false with the reason when the link is lost (no valid status for link_loss_s), after
  // shutdown, or on SIGINT/SIGTERM (the robot is then stopped and the connection closed). While lost
  // each call waits at most lost_wait_s; the link comes back by itself when status packets resume,
  // and after reconnect_after_s the stream is reopened and the handshake redone.
  robot::StatusUpdate nextStatus() override;

  // Sends one command (see the safety rules above). While the link is lost every command is replaced
  // by a STOP attempt.
  void send(const robot::MotionCommand& command) override;

  std::string name() const override { return name_; }

  // STOP, ENABLE 0, CLOSE, then closes the stream. Idempotent; never throws.
  void shutdown();

  // What SYNC2 said.
  const RobotIdentity& identity() const { return identity_; }
  bool connected() const { return connected_; }
  bool linkLost() const { return link_lost_; }
  ClientStats stats() const;
  // The time_s of the newest status received, on the configured status clock (0 before the first):
  // the clock the vision's replies are stamped with when it is the robot's.
  double statusClockS() const { return status_clock_s_; }

  // Simulator only (MobileSim, `speedy emulate`): asks for the true pose and waits up to `timeout_s`
  // for the SIMSTAT reply; status packets arriving meanwhile are kept for nextStatus(). nullopt on a
  // real robot (it ignores the request) or a lost link.
  std::optional<SimStat> querySimStat(double timeout_s = 1.0);
  // The newest SIMSTAT seen.
  const std::optional<SimStat>& latestSimStat() const { return latest_sim_stat_; }
  // Moves the simulated robot's true pose (not its odometry). False when the link is down.
  bool simSetPose(const robot::Pose2D& pose);
  // Back to the simulator's start pose.
  bool simReset();
  // Ends the simulator with `exit_code`.
  bool simExit(int exit_code = 0);

 private:
  void open(double handshake_timeout_s);
  void handshake(double timeout_s);
  // Reads once until `deadline`, decoding what arrives. False when the stream broke.
  bool pump(Deadline deadline);
  // `received_at_s`: when the packet's last byte reached the host (RobotStatus::time_s).
  void dispatch(const Packet& packet, double received_at_s);
  // Writes a packet; before anything but a STOP, inserts a STOP when one is due (gap, recovery).
  bool transmit(const std::vector<std::uint8_t>& bytes, bool is_stop);
  bool writeRaw(const std::vector<std::uint8_t>& bytes);
  void keepAlive();
  void declareLost(double now_s, const std::string& why);
  bool tryReconnect();
  robot::StatusUpdate failure(std::string error) const;
  std::string signalShutdown();

  StreamFactory open_stream_;
  std::string name_;
  PioneerClientConfig config_;
  std::unique_ptr<ByteStream> stream_;
  std::string stream_error_;  // why the stream broke, "" while it works
  // The part of a packet a blocked line did not take; written before anything else.
  std::vector<std::uint8_t> unsent_tail_;
  PacketDecoder decoder_;
  StatusDecoder status_decoder_;
  RobotIdentity identity_;
  bool connected_ = false;
  bool shut_down_ = false;
  bool link_lost_ = false;
  bool stop_due_ = false;
  std::string lost_reason_;
  double lost_since_s_ = 0.0;
  double last_reconnect_attempt_s_ = -1e9;
  double last_status_s_ = 0.0;
  double last_sent_s_ = -1e9;
  std::optional<robot::RobotStatus> unread_status_;
  std::optional<SimStat> latest_sim_stat_;
  std::uint64_t sim_stats_received_ = 0;
  ClientStats stats_;
  double status_clock_s_ = 0.0;
};

}  // namespace speedy::hw
