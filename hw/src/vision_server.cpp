#include "speedy/hw/vision_server.hpp"

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <condition_variable>
#include <exception>
#include <list>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "speedy/hw/host_clock.hpp"
#include "speedy/hw/tcp_stream.hpp"

namespace speedy::hw {
namespace {

constexpr std::size_t kReadChunkBytes = 4096;
// A client's unsent replies beyond this stop us reading its requests until it takes them.
constexpr std::size_t kMaxPendingOutputBytes = 64 * 1024;
// The poll loop wakes at least this often (idle checks).
constexpr double kMaxPollWaitS = 0.2;

struct Client {
  std::unique_ptr<TcpStream> stream;
  RequestParser parser;
  std::string output;
  double last_activity_s = 0.0;  // the last complete request, or progress on its replies
  double last_input_s = 0.0;     // the last byte of any kind (for unterminated requests)
  bool finish_after_flush = false;
  bool closing = false;

  std::string peer() const { return stream->describe(); }
};

// The first `burst` lines of each `interval_s`, then a count of the rest at the interval's end.
class LogThrottle {
 public:
  LogThrottle(int burst, double interval_s) : burst_(burst), interval_s_(interval_s) {}

  // True when this line may be logged now.
  bool admit(double now_s) {
    if (now_s >= window_end_s_) {
      window_end_s_ = now_s + interval_s_;
      logged_ = 0;
    }
    if (logged_ < burst_) {
      ++logged_;
      return true;
    }
    ++suppressed_;
    return false;
  }
  // After the window closed, the number of lines it kept back (then zero until the next ones).
  std::uint64_t takeSuppressed(double now_s) {
    if (suppressed_ == 0 || now_s < window_end_s_) return 0;
    const std::uint64_t count = suppressed_;
    suppressed_ = 0;
    return count;
  }
  double windowEndS() const { return window_end_s_; }
  bool holdsBack() const { return suppressed_ > 0; }

 private:
  int burst_;
  double interval_s_;
  double window_end_s_ = -1e300;
  int logged_ = 0;
  std::uint64_t suppressed_ = 0;
};

}  // namespace

struct VisionServer::Impl {
  Impl(robot::VisionSource& source_in, VisionServerConfig config_in)
      : source(source_in),
        config(std::move(config_in)),
        bad_request_log(config.logged_bad_requests, config.bad_request_log_interval_s) {}

  robot::VisionSource& source;  // sampling thread only
  const VisionServerConfig config;

  std::atomic<bool> is_running{false};
  std::atomic<bool> stopping{false};
  std::unique_ptr<TcpListener> listener;
  int wake_read = -1, wake_write = -1;
  std::thread sample_thread;
  std::thread network_thread;

  // The newest sample, shared by both threads.
  mutable std::mutex state_mutex;
  robot::ObservationPair sample;
  bool have_sample = false;
  double sampled_at_s = 0.0;  // host clock
  std::string source_error;
  VisionServerStats counters;

  // Sampling-thread pacing and stop; with sample_on_demand, the samples asked for and taken.
  std::mutex pace_mutex;
  std::condition_variable pace_wakeup;
  std::condition_variable sample_taken;
  std::uint64_t samples_asked = 0;
  std::uint64_t samples_taken = 0;

  // Finish notifications.
  std::mutex finish_mutex;
  std::condition_variable finish_signal;
  std::uint64_t finishes = 0;

  // Network thread only.
  LogThrottle bad_request_log;
  double listener_resume_s = 0.0;
  double accept_backoff_s = 0.0;

  void log(const std::string& line) const {
    if (config.log) config.log(line);
  }

  // ---- sampling thread ----
  void sampleLoop() {
    if (config.sample_on_demand) return sampleWhenAsked();
    double next_sample_s = hostClockS();
    while (!stopping.load()) {
      sampleSource();
      next_sample_s = std::max(next_sample_s + config.sample_interval_s, hostClockS());
      std::unique_lock lock(pace_mutex);
      const auto wait = std::chrono::duration<double>(next_sample_s - hostClockS());
      pace_wakeup.wait_for(lock, wait, [this] { return stopping.load(); });
    }
  }

  void sampleWhenAsked() {
    std::unique_lock lock(pace_mutex);
    while (true) {
      pace_wakeup.wait(lock, [this] { return stopping.load() || samples_taken < samples_asked; });
      if (stopping.load()) return;
      const std::uint64_t asked = samples_asked;
      lock.unlock();
      sampleSource();
      lock.lock();
      samples_taken = asked;
      sample_taken.notify_all();
    }
  }

  void sampleSource() {
    std::string error;
    robot::ObservationPair found;
    try {
      found = source.latestBoth();
      error = source.lastError();
    } catch (const std::exception& caught) {
      error = caught.what();
    }
    std::string change;
    {
      std::lock_guard lock(state_mutex);
      if (error.empty()) {
        sample = found;
        have_sample = true;
        sampled_at_s = hostClockS();
        ++counters.samples;
        if (!source_error.empty()) change = "vision source " + source.name() + " recovered";
      } else {
        sample = {};
        have_sample = false;
        ++counters.source_failures;
        if (error != source_error) {
          change = "vision source " + source.name() + " failed: " + error + "; answering 999 999";
        }
      }
      source_error = error;
    }
    if (!change.empty()) log(change);
  }

  robot::Observation servedObservation(robot::Landmark landmark) const {
    std::lock_guard lock(state_mutex);
    if (!have_sample ||
        (!config.sample_on_demand && hostClockS() - sampled_at_s > config.max_sample_age_s)) {
      return robot::Observation::notSeen(0.0);
    }
    return sample.of(landmark);
  }

  // ---- network thread ----
  void networkLoop() {
    std::list<Client> clients;
    std::vector<pollfd> polled;
    std::vector<Client*> polled_clients;
    while (!stopping.load()) {
      polled.clear();
      polled_clients.clear();
      const double now_s = hostClockS();
      const bool listening = now_s >= listener_resume_s;
      polled.push_back({wake_read, POLLIN, 0});
      polled.push_back({listening ? listener->fd() : -1, POLLIN, 0});
      double wake_at_s = now_s + kMaxPollWaitS;
      if (!listening) wake_at_s = std::min(wake_at_s, listener_resume_s);
      if (bad_request_log.holdsBack())
        wake_at_s = std::min(wake_at_s, bad_request_log.windowEndS());
      for (Client& client : clients) {
        short events = 0;
        if (client.output.size() < kMaxPendingOutputBytes && !client.finish_after_flush) {
          events |= POLLIN;
        }
        if (!client.output.empty()) events |= POLLOUT;
        polled.push_back({client.stream->fd(), events, 0});
        polled_clients.push_back(&client);
        wake_at_s = std::min(wake_at_s, client.last_activity_s + config.idle_timeout_s);
        if (client.parser.hasPending()) {
          wake_at_s = std::min(wake_at_s, client.last_input_s + config.unterminated_request_s);
        }
      }
      const int wait_ms = std::clamp(static_cast<int>((wake_at_s - now_s) * 1000.0) + 1, 0,
                                     static_cast<int>(kMaxPollWaitS * 1000.0));
      const int ready = ::poll(polled.data(), polled.size(), wait_ms);
      if (ready < 0 && errno != EINTR) {
        log(systemError("vision server: poll failed", errno));
        break;
      }
      if (stopping.load()) break;
      if (ready > 0 && (polled[1].revents & POLLIN)) acceptClients(clients);
      for (std::size_t k = 0; k < polled_clients.size(); ++k) {
        serviceClient(*polled_clients[k], polled[k + 2].revents);
      }
      expireClients(clients);
      reportSuppressedBadRequests();
    }
    clients.clear();
    std::lock_guard lock(state_mutex);
    counters.clients_connected = 0;
  }

  void acceptClients(std::list<Client>& clients) {
    while (true) {
      TcpListener::Accepted accepted = listener->acceptNow();
      if (accepted.error_number != 0) {
        restListener(accepted.error_number);
        return;
      }
      if (!accepted.stream) return;
      accept_backoff_s = 0.0;
      const double now_s = hostClockS();
      const std::string peer = accepted.stream->describe();
      if (static_cast<int>(clients.size()) >= config.max_clients && !evictIdlest(clients, now_s)) {
        static const std::string kRefusal = "ERR too many clients\r\n";
        accepted.stream->write(
            std::span(reinterpret_cast<const std::uint8_t*>(kRefusal.data()), kRefusal.size()),
            Clock::now());
        log("vision server: refused " + peer + ": already " + std::to_string(clients.size()) +
            " clients, all active within " + std::to_string(config.evict_idle_after_s) + " s");
        std::lock_guard lock(state_mutex);
        ++counters.clients_refused;
        continue;
      }
      Client& client = clients.emplace_back();
      client.stream = std::move(accepted.stream);
      client.parser = RequestParser(config.max_request_bytes);
      client.last_activity_s = client.last_input_s = now_s;
      std::lock_guard lock(state_mutex);
      ++counters.clients_accepted;
      counters.clients_connected = static_cast<int>(clients.size());
    }
  }

  // An accept() that failed for want of resources: stop polling the listener for a while, or the
  // loop would spin on a listener that stays readable.
  void restListener(int error_number) {
    accept_backoff_s = accept_backoff_s <= 0.0
                           ? config.accept_backoff_initial_s
                           : std::min(2.0 * accept_backoff_s, config.accept_backoff_max_s);
    listener_resume_s = hostClockS() + accept_backoff_s;
    std::uint64_t failures = 0;
    {
      std::lock_guard lock(state_mutex);
      failures = ++counters.accept_failures;
    }
    // One line per doubling at most: the first failure and then every time the backoff grows.
    if (failures == 1 || accept_backoff_s < config.accept_backoff_max_s) {
      log(systemError("vision server: accept failed", error_number) + "; not accepting for " +
          std::to_string(accept_backoff_s) + " s");
    }
  }

  // Closes the client that has gone longest without a complete request, if long enough. True when
  // a slot was freed.
  bool evictIdlest(std::list<Client>& clients, double now_s) {
    Client* idlest = nullptr;
    for (Client& client : clients) {
      if (client.closing) return true;  // a slot is about to free anyway
      if (idlest == nullptr || client.last_activity_s < idlest->last_activity_s) idlest = &client;
    }
    if (idlest == nullptr || now_s - idlest->last_activity_s < config.evict_idle_after_s) {
      return false;
    }
    static const std::string kEvicted = "ERR closed for a newer client (idle)\r\n";
    idlest->stream->write(
        std::span(reinterpret_cast<const std::uint8_t*>(kEvicted.data()), kEvicted.size()),
        Clock::now());
    log("vision server: closing " + idlest->peer() + " (no request for " +
        std::to_string(now_s - idlest->last_activity_s) + " s) to make room for a newer client");
    clients.remove_if([idlest](const Client& client) { return &client == idlest; });
    std::lock_guard lock(state_mutex);
    ++counters.clients_evicted;
    return true;
  }

  void serviceClient(Client& client, short revents) {
    if (client.closing) return;
    if (revents & (POLLIN | POLLHUP | POLLERR)) readRequests(client);
    if (!client.closing && client.parser.hasPending() &&
        hostClockS() - client.last_input_s >= config.unterminated_request_s) {
      if (auto request = client.parser.flushPending()) answer(client, *request);
    }
    if (!client.closing && !client.output.empty()) writeReplies(client);
    if (!client.closing && client.finish_after_flush && client.output.empty()) {
      client.closing = true;
    }
  }

  void readRequests(Client& client) {
    std::uint8_t buffer[kReadChunkBytes];
    const IoResult received = client.stream->read(buffer, Clock::now());
    if (received.broken()) {
      client.closing = true;  // the peer closed its side, or the connection failed
      return;
    }
    if (received.bytes == 0) return;
    client.last_input_s = hostClockS();
    std::vector<Request> requests;
    client.parser.feed(std::string_view(reinterpret_cast<const char*>(buffer), received.bytes),
                       requests);
    for (const Request& request : requests) {
      answer(client, request);
      if (client.finish_after_flush) break;  // the session is over: ignore what follows "2"
    }
  }

  void answer(Client& client, const Request& request) {
    switch (request.kind) {
      case RequestKind::kGreen:
      case RequestKind::kYellow: {
        client.last_activity_s = hostClockS();
        const robot::Landmark landmark = request.kind == RequestKind::kGreen
                                             ? robot::Landmark::kGreen
                                             : robot::Landmark::kYellow;
        client.output += formatReply(servedObservation(landmark));
        std::lock_guard lock(state_mutex);
        ++counters.requests_answered;
        return;
      }
      case RequestKind::kFinish: {
        client.last_activity_s = hostClockS();
        client.finish_after_flush = true;
        {
          std::lock_guard lock(state_mutex);
          ++counters.finishes;
        }
        log("vision server: " + client.peer() + " sent finish");
        {
          std::lock_guard lock(finish_mutex);
          ++finishes;
        }
        finish_signal.notify_all();
        if (config.on_finish) config.on_finish();
        return;
      }
      case RequestKind::kUnknown:
      case RequestKind::kTooLong: {
        const std::string line = formatError(request, config.max_request_bytes);
        client.output += line;
        const bool logged = bad_request_log.admit(hostClockS());
        if (logged) log("vision server: " + client.peer() + ": " + line.substr(0, line.size() - 2));
        std::lock_guard lock(state_mutex);
        ++counters.error_replies;
        if (!logged) ++counters.unlogged_bad_requests;
        return;
      }
    }
  }

  void reportSuppressedBadRequests() {
    const std::uint64_t count = bad_request_log.takeSuppressed(hostClockS());
    if (count > 0) {
      log("vision server: " + std::to_string(count) + " more bad requests in the last " +
          std::to_string(config.bad_request_log_interval_s) + " s, not logged one by one");
    }
  }

  void writeReplies(Client& client) {
    const IoResult sent =
        client.stream->write(std::span(reinterpret_cast<const std::uint8_t*>(client.output.data()),
                                       client.output.size()),
                             Clock::now());
    if (sent.broken()) {
      client.closing = true;  // EPIPE / ECONNRESET: the client vanished mid-reply
      return;
    }
    if (sent.bytes > 0) {
      client.output.erase(0, sent.bytes);
      client.last_activity_s = hostClockS();  // it is taking the replies to its requests
    }
  }

  void expireClients(std::list<Client>& clients) {
    const double now_s = hostClockS();
    std::uint64_t timed_out = 0;
    for (Client& client : clients) {
      if (!client.closing && now_s - client.last_activity_s > config.idle_timeout_s) {
        log("vision server: closing " + client.peer() + ": no request for more than " +
            std::to_string(config.idle_timeout_s) + " s");
        client.closing = true;
        ++timed_out;
      }
    }
    const std::size_t before = clients.size();
    clients.remove_if([](const Client& client) { return client.closing; });
    if (timed_out > 0 || clients.size() != before) {
      std::lock_guard lock(state_mutex);
      counters.clients_timed_out += timed_out;
      counters.clients_connected = static_cast<int>(clients.size());
    }
  }

  void closeWakePipe() {
    if (wake_read >= 0) ::close(wake_read);
    if (wake_write >= 0) ::close(wake_write);
    wake_read = wake_write = -1;
  }
};

VisionServer::VisionServer(robot::VisionSource& source, VisionServerConfig config)
    : impl_(std::make_unique<Impl>(source, std::move(config))) {}

VisionServer::~VisionServer() { stop(); }

int VisionServer::start() {
  Impl& s = *impl_;
  if (s.is_running.load()) throw std::logic_error("vision server: already running");
  auto listener = std::make_unique<TcpListener>(s.config.bind_address, s.config.port);
  int pipe_fds[2];
  if (::pipe2(pipe_fds, O_NONBLOCK | O_CLOEXEC) != 0) {
    throw std::system_error(errno, std::generic_category(), "vision server: pipe2()");
  }
  s.wake_read = pipe_fds[0];
  s.wake_write = pipe_fds[1];
  s.listener = std::move(listener);
  s.listener_resume_s = 0.0;
  s.accept_backoff_s = 0.0;
  {
    std::lock_guard lock(s.state_mutex);
    s.counters = {};
    s.have_sample = false;
    s.source_error.clear();
  }
  {
    std::lock_guard lock(s.finish_mutex);
    s.finishes = 0;
  }
  s.stopping = false;
  s.is_running = true;
  s.sample_thread = std::thread([&s] { s.sampleLoop(); });
  s.network_thread = std::thread([&s] { s.networkLoop(); });
  return s.listener->port();
}

void VisionServer::stop() {
  Impl& s = *impl_;
  if (!s.is_running.exchange(false)) return;
  s.stopping = true;
  { std::lock_guard lock(s.pace_mutex); }
  s.pace_wakeup.notify_all();
  s.sample_taken.notify_all();
  const char wake = 1;
  [[maybe_unused]] const ssize_t written = ::write(s.wake_write, &wake, 1);
  if (s.network_thread.joinable()) s.network_thread.join();
  if (s.sample_thread.joinable()) s.sample_thread.join();
  s.listener.reset();
  s.closeWakePipe();
}

bool VisionServer::running() const { return impl_->is_running.load(); }

int VisionServer::port() const { return impl_->listener ? impl_->listener->port() : 0; }

bool VisionServer::waitForFinish(double timeout_s) {
  std::unique_lock lock(impl_->finish_mutex);
  return impl_->finish_signal.wait_for(lock, std::chrono::duration<double>(timeout_s),
                                       [this] { return impl_->finishes > 0; });
}

void VisionServer::sampleNow() {
  Impl& s = *impl_;
  std::unique_lock lock(s.pace_mutex);
  if (!s.is_running.load()) return;
  const std::uint64_t wanted = ++s.samples_asked;
  s.pace_wakeup.notify_all();
  s.sample_taken.wait(lock,
                      [&s, wanted] { return s.stopping.load() || s.samples_taken >= wanted; });
}

VisionServerStats VisionServer::stats() const {
  std::lock_guard lock(impl_->state_mutex);
  return impl_->counters;
}

robot::ObservationPair VisionServer::currentObservations() const {
  return {impl_->servedObservation(robot::Landmark::kGreen),
          impl_->servedObservation(robot::Landmark::kYellow)};
}

std::string VisionServer::sourceError() const {
  std::lock_guard lock(impl_->state_mutex);
  return impl_->source_error;
}

}  // namespace speedy::hw
