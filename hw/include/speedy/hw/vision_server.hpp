#pragma once
// The vision program as a TCP server, wire-compatible with the original (SPEC section 3, protocol in
// vision_protocol.hpp), serving a robot::VisionSource it is handed (in `speedy vision-server` and
// `speedy emulate`: the detector on a camera). A sampling thread keeps asking the source for both
// landmarks; a network thread (poll()) answers every request at once from the newest sample, so a
// request never waits for a frame. hw/ never sees the detector.
//
// Robustness, beyond the original:
//   - binds 127.0.0.1 unless told otherwise; at most `max_clients` connections. When every slot is
//     taken, the newcomer evicts the client that has gone longest without a complete request, if
//     that is at least `evict_idle_after_s`: the most recent client always gets a slot from idle
//     ones. Otherwise the newcomer is told "ERR too many clients" and closed;
//   - only complete requests ("0", "1", "2") count as activity: a connection without one for
//     `idle_timeout_s` is closed, so bytes trickled without a request cannot hold a slot;
//   - requests split over reads or coalesced in one read both work; unknown or oversized requests
//     get one error line and the connection stays usable; the log shows the first
//     `logged_bad_requests` of them per `bad_request_log_interval_s`, then one line with the count;
//   - a client that sends without reading is not read from until it has taken its replies
//     (bounded memory); a client vanishing mid-reply only closes that connection (no SIGPIPE);
//   - a failed accept() (out of file descriptors) rests the listener, backing off from
//     `accept_backoff_initial_s` to `accept_backoff_max_s`, instead of spinning;
//   - a source that fails (lastError() not empty, or it throws), or a sample older than
//     `max_sample_age_s` (a stuck camera), answers 999 999 and the reason is logged once per
//     change, never fatal.
// "2" (finish) ends that client's session: pending replies are sent, the connection is closed,
// `on_finish` runs and waitForFinish() returns.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "speedy/hw/vision_protocol.hpp"
#include "speedy/robot/vision_source.hpp"

namespace speedy::hw {

struct VisionServerConfig {
  std::string bind_address = "127.0.0.1";  // IPv4 address or host name; "0.0.0.0" for all
  int port = kDefaultVisionPort;           // 0 = any free port (start() returns it)
  int max_clients = 8;
  double idle_timeout_s = 60.0;     // no complete request this long: the connection is closed
  double evict_idle_after_s = 1.0;  // see the eviction rule above
  std::size_t max_request_bytes = 32;
  // An unknown request with no separator is answered after the line has been quiet this long.
  double unterminated_request_s = 0.05;
  // The sampling thread asks the source at most this often (a real camera's grab() paces it).
  double sample_interval_s = 1.0 / 30.0;
  // Samples older than this (host time) are not served: the answer is 999 999.
  double max_sample_age_s = 1.0;
  // The source is sampled only when sampleNow() asks, never on the clock, and a sample is served
  // however old it is: a lockstep emulator takes one sample of each status cycle, so a reply is
  // about the world the client's last status packet describes, as in an in-process trial.
  bool sample_on_demand = false;
  int logged_bad_requests = 5;
  double bad_request_log_interval_s = 10.0;
  double accept_backoff_initial_s = 0.05;
  double accept_backoff_max_s = 1.0;
  // Receives one line per notable event (source failure and recovery, refused and evicted clients,
  // bad requests, accept failures). Called from the server's threads; empty = silent.
  std::function<void(const std::string&)> log;
  // Runs on the network thread when a client sends "2".
  std::function<void()> on_finish;
};

struct VisionServerStats {
  std::uint64_t samples = 0;            // good samples of the source
  std::uint64_t source_failures = 0;    // samples that failed
  std::uint64_t requests_answered = 0;  // green and yellow
  std::uint64_t error_replies = 0;
  std::uint64_t unlogged_bad_requests = 0;  // error replies the log only counted
  std::uint64_t finishes = 0;
  std::uint64_t clients_accepted = 0;
  std::uint64_t clients_refused = 0;    // every slot taken by a recently active client
  std::uint64_t clients_evicted = 0;    // idle clients closed to make room for a newcomer
  std::uint64_t clients_timed_out = 0;  // idle
  std::uint64_t accept_failures = 0;    // accept() calls that failed (EMFILE...)
  int clients_connected = 0;
};

class VisionServer {
 public:
  // `source` must outlive the server; only the sampling thread calls it.
  explicit VisionServer(robot::VisionSource& source, VisionServerConfig config = {});
  ~VisionServer();  // stop()
  VisionServer(const VisionServer&) = delete;
  VisionServer& operator=(const VisionServer&) = delete;

  // Binds, listens and starts both threads; returns the bound port. Throws std::system_error when
  // the address cannot be bound (the message names address and port), std::invalid_argument for an
  // address that does not resolve, std::logic_error when already running.
  int start();
  // Closes every connection and joins the threads; safe to call twice or before start().
  void stop();

  bool running() const;
  int port() const;  // the bound port, 0 before start()

  // Waits until some client has sent "2" (counting from start()); false on timeout.
  bool waitForFinish(double timeout_s);
  // With sample_on_demand: returns once the sampling thread has sampled the source after this
  // call (or the server stopped). Called from any one thread.
  void sampleNow();

  VisionServerStats stats() const;
  // The newest sample as it would be served (not seen when the source is failing or stale).
  robot::ObservationPair currentObservations() const;
  // Why the source gave no sample last time; empty while it works.
  std::string sourceError() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace speedy::hw
