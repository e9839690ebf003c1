// VisionServer over real loopback TCP sockets: the original client's exact bytes, split and
// coalesced requests, garbage, oversized input, many clients, a client vanishing mid-reply,
// finish, idle and client limits, eviction, bad-request log throttling, accept() failures, and a
// failing or stuck source.

#include <sys/resource.h>

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "speedy/hw/vision_server.hpp"
#include "vision_fixtures.hpp"

namespace speedy::hw {
namespace {

using namespace std::string_literals;
using test::connectLoopback;
using testing::closedByPeer;
using testing::readLines;
using testing::ScriptedSource;
using testing::writeBytes;

// An owned test socket.
struct Connection {
  explicit Connection(int port) : fd(connectLoopback(port)) {}
  ~Connection() {
    if (fd >= 0) ::close(fd);
  }
  int fd;
};

class VisionServerTest : public ::testing::Test {
 protected:
  // Starts a server on a free port and waits for its first sample.
  void startServer(VisionServerConfig config = {}) {
    config.port = 0;
    config.sample_interval_s = 0.01;
    config.log = [this](const std::string& line) {
      std::lock_guard lock(log_mutex_);
      log_.push_back(line);
    };
    server_ = std::make_unique<VisionServer>(source_, config);
    port_ = server_->start();
    ASSERT_GT(port_, 0);
    for (int k = 0; k < 200 && !server_->currentObservations().green.seen(); ++k) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    const robot::ObservationPair detection = server_->currentObservations();
    ASSERT_TRUE(detection.green.seen());
    ASSERT_TRUE(detection.yellow.seen());
    green_reply_ = formatReply(detection.green);
    yellow_reply_ = formatReply(detection.yellow);
  }

  std::string logText() {
    std::lock_guard lock(log_mutex_);
    std::string text;
    for (const auto& line : log_) text += line + "\n";
    return text;
  }

  ScriptedSource source_;
  std::unique_ptr<VisionServer> server_;
  int port_ = 0;
  std::string green_reply_, yellow_reply_;
  std::mutex log_mutex_;
  std::vector<std::string> log_;
};

TEST_F(VisionServerTest, AnswersTheOriginalClientsExactBytes) {
  startServer();
  Connection connection(port_);
  ASSERT_GE(connection.fd, 0);
  // write(fd, "0", sizeof("0")): the digit and its NUL.
  ASSERT_EQ(::write(connection.fd, "0", sizeof("0")), 2);
  EXPECT_EQ(readLines(connection.fd, 1), green_reply_);
  ASSERT_EQ(::write(connection.fd, "1", sizeof("1")), 2);
  EXPECT_EQ(readLines(connection.fd, 1), yellow_reply_);
  // The original read one reply of up to 256 bytes and sscanf'ed it.
  ASSERT_EQ(::write(connection.fd, "0", sizeof("0")), 2);
  char buffer[256] = {};
  ASSERT_GT(::read(connection.fd, buffer, sizeof buffer - 1), 0);
  int x = 0, y = 0;
  ASSERT_EQ(std::sscanf(buffer, "%d %d\r\n", &x, &y), 2);
  EXPECT_EQ(x, 120);  // what the source sees
  EXPECT_EQ(y, 150);
}

TEST_F(VisionServerTest, AcceptsEveryEnding) {
  startServer();
  Connection connection(port_);
  for (const std::string& request : {"0\0"s, "0\n"s, "0\r\n"s, "0"s}) {
    writeBytes(connection.fd, request);
    EXPECT_EQ(readLines(connection.fd, 1), green_reply_) << "request of " << request.size();
  }
}

TEST_F(VisionServerTest, SplitAndCoalescedRequests) {
  startServer();
  Connection connection(port_);
  // Three requests in one write.
  writeBytes(connection.fd,
             "0\0"s
             "1\0"s
             "0\0"s);
  EXPECT_EQ(readLines(connection.fd, 3), green_reply_ + yellow_reply_ + green_reply_);
  // One request's ending split from its digit, and a request split across two writes.
  writeBytes(connection.fd, "1\r");
  EXPECT_EQ(readLines(connection.fd, 1), yellow_reply_);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  writeBytes(connection.fd, "\n0");
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  writeBytes(connection.fd, "\0"s);
  EXPECT_EQ(readLines(connection.fd, 1), green_reply_);
  // Nothing more arrives: every request got exactly one reply.
  EXPECT_EQ(readLines(connection.fd, 1, 0.1), "");
}

TEST_F(VisionServerTest, GarbageGetsAnErrorLineAndTheConnectionStaysUsable) {
  startServer();
  Connection connection(port_);
  writeBytes(connection.fd, "hello\n");
  EXPECT_EQ(readLines(connection.fd, 1), "ERR unknown request 'hello' (expected 0, 1 or 2)\r\n");
  writeBytes(connection.fd, "\xff\xfe\x01\r\n0\0"s);
  EXPECT_EQ(readLines(connection.fd, 2),
            "ERR unknown request '\\xff\\xfe\\x01' (expected 0, 1 or 2)\r\n" + green_reply_);
  // Garbage the client never terminates is answered once the line goes quiet.
  writeBytes(connection.fd, "x");
  EXPECT_EQ(readLines(connection.fd, 1), "ERR unknown request 'x' (expected 0, 1 or 2)\r\n");
  writeBytes(connection.fd, "1");
  EXPECT_EQ(readLines(connection.fd, 1), yellow_reply_);
  EXPECT_GE(server_->stats().error_replies, 3u);
}

TEST_F(VisionServerTest, OversizedInputGetsOneErrorLine) {
  VisionServerConfig config;
  config.max_request_bytes = 32;
  startServer(config);
  Connection connection(port_);
  writeBytes(connection.fd, std::string(100000, 'A') + "\n" + "0\0"s);
  EXPECT_EQ(readLines(connection.fd, 2),
            "ERR request longer than 32 bytes (expected 0, 1 or 2)\r\n" + green_reply_);
}

TEST_F(VisionServerTest, ManyClientsAtOnce) {
  VisionServerConfig config;
  config.max_clients = 8;
  startServer(config);
  std::atomic<int> good{0};
  std::vector<std::thread> clients;
  for (int c = 0; c < 8; ++c) {
    clients.emplace_back([&, c] {
      Connection connection(port_);
      if (connection.fd < 0) return;
      for (int k = 0; k < 50; ++k) {
        const bool green = (k + c) % 2 == 0;
        writeBytes(connection.fd, green ? "0\0"s : "1\0"s);
        if (readLines(connection.fd, 1) == (green ? green_reply_ : yellow_reply_)) ++good;
      }
    });
  }
  for (auto& client : clients) client.join();
  EXPECT_EQ(good.load(), 8 * 50);
  EXPECT_EQ(server_->stats().requests_answered, 8u * 50u);
}

TEST_F(VisionServerTest, ClientsBeyondTheLimitAreRefusedOthersServed) {
  VisionServerConfig config;
  config.max_clients = 2;
  startServer(config);
  Connection first(port_), second(port_);
  writeBytes(first.fd, "0\0"s);
  writeBytes(second.fd, "0\0"s);
  EXPECT_EQ(readLines(first.fd, 1), green_reply_);
  EXPECT_EQ(readLines(second.fd, 1), green_reply_);
  Connection third(port_);
  EXPECT_EQ(readLines(third.fd, 1), "ERR too many clients\r\n");
  EXPECT_TRUE(closedByPeer(third.fd));
  writeBytes(first.fd, "1\0"s);
  EXPECT_EQ(readLines(first.fd, 1), yellow_reply_);
  EXPECT_EQ(server_->stats().clients_refused, 1u);
}

TEST_F(VisionServerTest, AClientVanishingMidReplyDoesNotDisturbTheServer) {
  startServer();
  Connection steady(port_);
  for (int round = 0; round < 5; ++round) {
    // A client floods requests and disappears without reading, while the server is still
    // writing replies: a plain close (the server's next writes meet a reset: EPIPE, which would
    // be a SIGPIPE) or, on odd rounds, a hard reset (SO_LINGER 0).
    const int rude = connectLoopback(port_);
    ASSERT_GE(rude, 0);
    std::string flood;
    for (int k = 0; k < 20000; ++k) flood += "0\0"s;
    ::send(rude, flood.data(), flood.size(), MSG_NOSIGNAL);
    if (round % 2 == 1) {
      linger hard_close{1, 0};
      ::setsockopt(rude, SOL_SOCKET, SO_LINGER, &hard_close, sizeof hard_close);
    }
    ::close(rude);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    writeBytes(steady.fd, "1\0"s);
    EXPECT_EQ(readLines(steady.fd, 1), yellow_reply_) << "round " << round;
  }
  EXPECT_TRUE(server_->running());
  Connection fresh(port_);
  writeBytes(fresh.fd, "0\0"s);
  EXPECT_EQ(readLines(fresh.fd, 1), green_reply_);
}

TEST_F(VisionServerTest, ASlowReaderIsServedWithBoundedBuffers) {
  startServer();
  Connection slow(port_);
  std::string flood;
  for (int k = 0; k < 100000; ++k) flood += "0"s;
  std::thread writer([&] { ::send(slow.fd, flood.data(), flood.size(), MSG_NOSIGNAL); });
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  // Meanwhile another client is answered at once.
  Connection other(port_);
  writeBytes(other.fd, "1\0"s);
  EXPECT_EQ(readLines(other.fd, 1, 0.5), yellow_reply_);
  // The slow reader gets every reply in the end.
  std::string replies;
  while (static_cast<int>(std::count(replies.begin(), replies.end(), '\n')) < 100000) {
    const std::string more = readLines(slow.fd, 1, 2.0);
    if (more.empty()) break;
    replies += more;
  }
  writer.join();
  EXPECT_EQ(static_cast<int>(std::count(replies.begin(), replies.end(), '\n')), 100000);
}

TEST_F(VisionServerTest, FinishEndsThatSessionOnly) {
  std::atomic<int> finishes{0};
  VisionServerConfig config;
  config.on_finish = [&finishes] { ++finishes; };
  startServer(config);
  Connection navigation(port_), other(port_);
  writeBytes(navigation.fd,
             "0\0"s
             "2\0"s
             "0\0"s);  // what follows "2" is ignored
  EXPECT_EQ(readLines(navigation.fd, 2), green_reply_);
  EXPECT_TRUE(closedByPeer(navigation.fd));
  EXPECT_TRUE(server_->waitForFinish(1.0));
  EXPECT_EQ(finishes.load(), 1);
  EXPECT_EQ(server_->stats().finishes, 1u);
  writeBytes(other.fd, "1\0"s);
  EXPECT_EQ(readLines(other.fd, 1), yellow_reply_);
  EXPECT_NE(logText().find("sent finish"), std::string::npos);
}

TEST_F(VisionServerTest, WaitForFinishTimesOutWithoutOne) {
  startServer();
  EXPECT_FALSE(server_->waitForFinish(0.05));
}

TEST_F(VisionServerTest, IdleClientsAreClosed) {
  VisionServerConfig config;
  config.idle_timeout_s = 0.2;
  startServer(config);
  Connection idle(port_);
  writeBytes(idle.fd, "0\0"s);
  EXPECT_EQ(readLines(idle.fd, 1), green_reply_);
  const auto start = std::chrono::steady_clock::now();
  EXPECT_TRUE(closedByPeer(idle.fd, 2.0));
  EXPECT_GE(std::chrono::steady_clock::now() - start, std::chrono::milliseconds(150));
  // The server counts the timeout just after closing the socket: give its thread a moment.
  for (int k = 0; k < 200 && server_->stats().clients_timed_out == 0; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_EQ(server_->stats().clients_timed_out, 1u);
}

TEST_F(VisionServerTest, TrickledSeparatorsDoNotKeepAClientAlive) {
  VisionServerConfig config;
  config.idle_timeout_s = 0.3;
  startServer(config);
  Connection trickler(port_);
  writeBytes(trickler.fd, "0\0"s);
  EXPECT_EQ(readLines(trickler.fd, 1), green_reply_);
  // Newlines every 50 ms are bytes, not requests: the idle timer runs on.
  std::atomic<bool> closed{false};
  std::thread trickle([&] {
    for (int k = 0; k < 40 && !closed.load(); ++k) {
      ::send(trickler.fd, "\n", 1, MSG_NOSIGNAL);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
  closed = closedByPeer(trickler.fd, 1.5);
  trickle.join();
  EXPECT_TRUE(closed);
  EXPECT_EQ(server_->stats().clients_timed_out, 1u);
}

TEST_F(VisionServerTest, ANewcomerTakesTheSlotOfTheIdlestClientWhenFull) {
  VisionServerConfig config;
  config.max_clients = 2;
  config.evict_idle_after_s = 0.2;
  startServer(config);
  Connection oldest(port_), older(port_);
  writeBytes(oldest.fd, "0\0"s);
  EXPECT_EQ(readLines(oldest.fd, 1), green_reply_);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  writeBytes(older.fd, "0\0"s);
  EXPECT_EQ(readLines(older.fd, 1), green_reply_);
  // Both hold their slot by trickling separators only, for longer than the eviction age.
  for (int k = 0; k < 6; ++k) {
    writeBytes(oldest.fd, "\n");
    writeBytes(older.fd, "\r\n");
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  // The most recent client is served; the one longest without a request makes room.
  Connection newest(port_);
  writeBytes(newest.fd, "1\0"s);
  EXPECT_EQ(readLines(newest.fd, 1), yellow_reply_);
  EXPECT_EQ(readLines(oldest.fd, 1), "ERR closed for a newer client (idle)\r\n");
  EXPECT_TRUE(closedByPeer(oldest.fd));
  writeBytes(older.fd, "0\0"s);
  EXPECT_EQ(readLines(older.fd, 1), green_reply_);
  EXPECT_EQ(server_->stats().clients_evicted, 1u);
  EXPECT_EQ(server_->stats().clients_refused, 0u);
}

TEST_F(VisionServerTest, BadRequestsAreLoggedAFewAtATimeThenCounted) {
  VisionServerConfig config;
  config.logged_bad_requests = 5;
  config.bad_request_log_interval_s = 0.3;
  startServer(config);
  Connection flooder(port_);
  std::string garbage;
  for (int k = 0; k < 500; ++k) garbage += "x\n";
  writeBytes(flooder.fd, garbage);
  const std::string replies = readLines(flooder.fd, 500, 5.0);
  EXPECT_EQ(std::count(replies.begin(), replies.end(), '\n'), 500);
  // Every request is answered, but the log holds 5 lines and then one count.
  std::string summary;
  for (int k = 0; k < 200 && summary.empty(); ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    const std::string text = logText();
    if (const auto at = text.find("495 more bad requests"); at != std::string::npos) {
      summary = text.substr(at);
    }
  }
  const std::string text = logText();
  std::size_t logged = 0;
  for (std::size_t at = text.find("unknown request"); at != std::string::npos;
       at = text.find("unknown request", at + 1)) {
    ++logged;
  }
  EXPECT_EQ(logged, 5u) << text;
  EXPECT_FALSE(summary.empty()) << text;
  EXPECT_EQ(server_->stats().error_replies, 500u);
  EXPECT_EQ(server_->stats().unlogged_bad_requests, 495u);
}

// Lowers this process's descriptor limit for a scope, so that the server's accept() fails with
// EMFILE while a connection waits; restores it on the way out.
class DescriptorLimit {
 public:
  explicit DescriptorLimit(rlim_t soft) {
    ::getrlimit(RLIMIT_NOFILE, &saved_);
    rlimit lowered = saved_;
    lowered.rlim_cur = soft;
    ::setrlimit(RLIMIT_NOFILE, &lowered);
  }
  ~DescriptorLimit() { ::setrlimit(RLIMIT_NOFILE, &saved_); }

 private:
  rlimit saved_{};
};

double processCpuSeconds() {
  rusage usage{};
  ::getrusage(RUSAGE_SELF, &usage);
  return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec +
         1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

TEST_F(VisionServerTest, OutOfDescriptorsTheServerBacksOffInsteadOfSpinning) {
  VisionServerConfig config;
  config.accept_backoff_initial_s = 0.05;
  config.accept_backoff_max_s = 0.2;
  startServer(config);
  const int waiting = ::socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(waiting, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(port_));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  double cpu_s = 0.0;
  std::uint64_t failures = 0;
  {
    // No descriptor above the lowest free one: the accept of the waiting connection fails.
    const int lowest_free = ::dup(0);
    ASSERT_GE(lowest_free, 0);
    ::close(lowest_free);
    const DescriptorLimit limit(static_cast<rlim_t>(lowest_free));
    ASSERT_EQ(::connect(waiting, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
    const double cpu_before_s = processCpuSeconds();
    std::this_thread::sleep_for(std::chrono::milliseconds(600));
    cpu_s = processCpuSeconds() - cpu_before_s;
    failures = server_->stats().accept_failures;
  }
  // A spinning loop burns the 0.6 s on one core and fails accept() tens of thousands of times.
  EXPECT_GE(failures, 1u);
  EXPECT_LE(failures, 12u);
  EXPECT_LT(cpu_s, 0.15);
  EXPECT_NE(logText().find("accept failed"), std::string::npos);
  // Descriptors again: the waiting client is served once the listener rests no more.
  writeBytes(waiting, "0\0"s);
  EXPECT_EQ(readLines(waiting, 1), green_reply_);
  ::close(waiting);
}

TEST_F(VisionServerTest, AFailingSourceAnswers999AndSaysWhy) {
  startServer();
  Connection connection(port_);
  source_.fail("USB cable unplugged");
  for (int k = 0; k < 200 && server_->sourceError().empty(); ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_EQ(server_->sourceError(), "USB cable unplugged");
  writeBytes(connection.fd,
             "0\0"s
             "1\0"s);
  EXPECT_EQ(readLines(connection.fd, 2), "999 999\r\n999 999\r\n");
  EXPECT_NE(logText().find("USB cable unplugged"), std::string::npos);
  // A source that throws is a failure too, not a crash.
  source_.fail(std::nullopt);
  source_.throwOnSample("driver exploded");
  for (int k = 0; k < 200 && server_->sourceError() != "driver exploded"; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_EQ(server_->sourceError(), "driver exploded");
  writeBytes(connection.fd, "0\0"s);
  EXPECT_EQ(readLines(connection.fd, 1), "999 999\r\n");
  // Recovery: answers again.
  source_.throwOnSample(std::nullopt);
  for (int k = 0; k < 200 && !server_->sourceError().empty(); ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  writeBytes(connection.fd, "0\0"s);
  EXPECT_EQ(readLines(connection.fd, 1), green_reply_);
  EXPECT_NE(logText().find("recovered"), std::string::npos);
}

TEST_F(VisionServerTest, AStuckSourceIsNotServedAsFresh) {
  VisionServerConfig config;
  config.max_sample_age_s = 0.1;
  startServer(config);
  source_.setDelay(0.4);  // the next sample blocks long past the allowed age
  std::this_thread::sleep_for(std::chrono::milliseconds(250));
  Connection connection(port_);
  writeBytes(connection.fd, "0\0"s);
  EXPECT_EQ(readLines(connection.fd, 1), "999 999\r\n");
  source_.setDelay(0.0);
}

TEST_F(VisionServerTest, StopClosesConnectionsAndAllowsARestart) {
  startServer();
  Connection connection(port_);
  writeBytes(connection.fd, "0\0"s);
  EXPECT_EQ(readLines(connection.fd, 1), green_reply_);
  server_->stop();
  EXPECT_FALSE(server_->running());
  EXPECT_TRUE(closedByPeer(connection.fd));
  server_->stop();  // twice is fine
  const int port = server_->start();
  EXPECT_GT(port, 0);
  // A restarted server has no sample until its sampler's first one (it answers 999 999 until then).
  for (int k = 0; k < 200 && !server_->currentObservations().yellow.seen(); ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  Connection again(port);
  writeBytes(again.fd, "1\0"s);
  EXPECT_EQ(readLines(again.fd, 1), yellow_reply_);
}

TEST_F(VisionServerTest, ABusyPortIsAClearError) {
  startServer();
  VisionServerConfig config;
  config.port = port_;
  VisionServer second(source_, config);
  try {
    second.start();
    FAIL() << "binding a busy port must fail";
  } catch (const std::system_error& error) {
    EXPECT_NE(std::string(error.what()).find("127.0.0.1:" + std::to_string(port_)),
              std::string::npos)
        << error.what();
  }
  VisionServerConfig bad;
  bad.bind_address = "no.such.host.invalid";
  bad.port = 0;
  VisionServer third(source_, bad);
  EXPECT_THROW(third.start(), std::invalid_argument);
}

TEST_F(VisionServerTest, StartingTwiceIsALogicError) {
  startServer();
  EXPECT_THROW(server_->start(), std::logic_error);
}

}  // namespace
}  // namespace speedy::hw
