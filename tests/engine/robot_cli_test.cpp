// What the laptop on the robot runs, through the real `speedy` binary, in both builds (the
// robot-only one has no other CLI test): `speedy vision-server` on a file camera and `speedy dock
// --robot tcp:... --vision tcp:...` driving a kinematic Pioneer behind the protocol server
// (hw::PioneerServer), with no simulator anywhere.

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "hw/link_fixtures.hpp"
#include "speedy/hw/pioneer_server.hpp"
#include "speedy/hw/tcp_stream.hpp"
#include "support/test_files.hpp"

namespace speedy::engine {
namespace {

using test::shell;

const std::string kSpeedy = std::string(SPEEDY_BINARY_DIR) + "/speedy";
const std::string kLabMap = std::string(SPEEDY_SOURCE_DIR) + "/maps/lab.map";
// A rendered frame of the lab, as the webcam would give it.
const std::string kFrame =
    std::string(SPEEDY_SOURCE_DIR) + "/tests/controller/data/vision/rendered/images/000000.png";

// The kinematic Pioneer of the hw tests behind the protocol server on a free TCP port, served by
// a thread until the end of the test.
class ServedPioneer {
 public:
  explicit ServedPioneer(const robot::Pose2D& start) : robot_(start) {
    server_ = std::make_unique<hw::PioneerServer>(robot_);
    auto listener = std::make_unique<hw::TcpListener>("127.0.0.1", 0);
    port_ = listener->port();
    server_->addListener(std::move(listener));
    thread_ = std::thread([this] { server_->run(stop_); });
  }
  ~ServedPioneer() {
    stop_ = true;
    thread_.join();
  }
  std::string spec() const { return "tcp:127.0.0.1:" + std::to_string(port_); }
  hw::ServerStats stats() const { return server_->stats(); }

 private:
  hw::testing::KinematicPioneer robot_;
  std::unique_ptr<hw::PioneerServer> server_;
  int port_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// A child process, killed and reaped when the test leaves early.
class ChildProcess {
 public:
  explicit ChildProcess(pid_t pid) : pid_(pid) {}
  ~ChildProcess() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  pid_t pid() const { return pid_; }
  // Waits up to `timeout` for the child to exit; its wait status, or nothing if it still runs.
  std::optional<int> waitFor(std::chrono::milliseconds timeout) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    int status = 0;
    while (::waitpid(pid_, &status, WNOHANG) == 0) {
      if (std::chrono::steady_clock::now() >= until) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    pid_ = -1;
    return status;
  }

 private:
  pid_t pid_;
};

// `speedy vision-server --camera file:kFrame --port PORT --exit-on-finish` in a child process, its
// output in `log`. posix_spawn: this process has threads (the served Pioneer), so nothing may run
// between a fork and the exec.
pid_t startVisionServer(int port, const std::string& log) {
  const std::string camera = "file:" + kFrame;
  const std::string port_text = std::to_string(port);
  std::vector<std::string> args = {kSpeedy,  "vision-server", "--camera",        camera,
                                   "--port", port_text,       "--exit-on-finish"};
  std::vector<char*> argv;
  for (std::string& arg : args) argv.push_back(arg.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  ::posix_spawn_file_actions_init(&actions);
  ::posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
  ::posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = -1;
  const int error = ::posix_spawn(&pid, kSpeedy.c_str(), &actions, nullptr, argv.data(), environ);
  ::posix_spawn_file_actions_destroy(&actions);
  return error == 0 ? pid : -1;
}

// A TCP port nothing listens on now: the kernel's pick for a listener that is then closed.
int freePort() { return hw::TcpListener("127.0.0.1", 0).port(); }

TEST(RobotCli, DockDrivesAPioneerOverTcpWithTheVisionServer) {
  ServedPioneer pioneer({6900, 1000, 135});
  const int vision_port = freePort();
  const std::string log = (std::filesystem::temp_directory_path() /
                           ("speedy_robot_cli_" + std::to_string(::getpid()) + "_vision.log"))
                              .string();
  ChildProcess server(startVisionServer(vision_port, log));
  ASSERT_GT(server.pid(), 0) << "cannot start " << kSpeedy;
  // The client retries the vision server's port until it listens (hw::VisionClientConfig).
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const std::string vision = "tcp:127.0.0.1:" + std::to_string(vision_port);
  const auto [status, output] =
      shell(kSpeedy + " dock --map " + kLabMap + " --robot " + pioneer.spec() + " --vision " +
            vision + " --max-time 2 --json 2>/dev/null");

  // Not docked in 2 s from the door: exit status 2, the record naming the backends.
  EXPECT_EQ(status, 2) << output;
  const nlohmann::json result = nlohmann::json::parse(output, nullptr, false);
  ASSERT_FALSE(result.is_discarded()) << output;
  EXPECT_EQ(result["outcome"], "TIMEOUT") << output;
  EXPECT_EQ(result["robot"], pioneer.spec());
  EXPECT_EQ(result["vision"], vision);
  EXPECT_EQ(result["config_hash"].get<std::string>().size(), 16u);
  // The controller drove the robot through the link and judged it by SIM_STAT (the protocol
  // server answers it, as `speedy emulate` does).
  const hw::ServerStats stats = pioneer.stats();
  EXPECT_GT(stats.motion_commands, 0u);
  EXPECT_GT(stats.sim_stats_sent, 0u);

  // Not docked: the dock never said "2" (the original program says it only once docked), so the
  // vision server, which would end on it, still runs.
  EXPECT_FALSE(server.waitFor(std::chrono::seconds(1)).has_value())
      << "the vision server ended: the dock sent \"2\" without having docked";
  std::filesystem::remove(log);
}

}  // namespace
}  // namespace speedy::engine
