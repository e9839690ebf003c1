// What the laptop on the robot runs, through the real `speedy` binary, in both builds (the
// robot-only one has no other CLI test): `speedy vision-server` on a file camera and `speedy dock
// --robot tcp:... --vision tcp:...` driving a kinematic Pioneer behind the protocol server
// (hw::PioneerServer), with no simulator anywhere.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "hw/link_fixtures.hpp"
#include "speedy/hw/pioneer_server.hpp"
#include "speedy/hw/tcp_stream.hpp"

namespace speedy::engine {
namespace {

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

// `speedy vision-server --camera file:kFrame --port PORT --exit-on-finish` in a child process, its
// output in `log`.
pid_t startVisionServer(int port, const std::string& log) {
  const pid_t server = ::fork();
  if (server == 0) {
    ::freopen(log.c_str(), "w", stdout);
    ::freopen(log.c_str(), "a", stderr);
    const std::string camera = "file:" + kFrame;
    const std::string port_text = std::to_string(port);
    ::execl(kSpeedy.c_str(), kSpeedy.c_str(), "vision-server", "--camera", camera.c_str(), "--port",
            port_text.c_str(), "--exit-on-finish", nullptr);
    ::_exit(127);
  }
  return server;
}

// Runs `command` through the shell: its exit status and its stdout.
std::pair<int, std::string> shell(const std::string& command) {
  std::string output;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return {-1, output};
  std::array<char, 4096> buffer{};
  std::size_t got = 0;
  while ((got = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) {
    output.append(buffer.data(), got);
  }
  const int status = ::pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

TEST(RobotCli, DockDrivesAPioneerOverTcpWithTheVisionServer) {
  ServedPioneer pioneer({6900, 1000, 135});
  std::mt19937 random(static_cast<unsigned>(::getpid()));
  const int vision_port = 30000 + static_cast<int>(random() % 20000);
  const std::string log = (std::filesystem::temp_directory_path() /
                           ("speedy_robot_cli_" + std::to_string(::getpid()) + "_vision.log"))
                              .string();
  const pid_t server = startVisionServer(vision_port, log);
  ASSERT_GE(server, 0);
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

  // The dock's end of session stops the vision server.
  int server_status = 0;
  for (int i = 0; i < 100 && ::waitpid(server, &server_status, WNOHANG) == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (::waitpid(server, &server_status, WNOHANG) == 0) {
    ::kill(server, SIGKILL);
    ::waitpid(server, &server_status, 0);
    FAIL() << "the vision server did not end on the dock's finish";
  }
  EXPECT_TRUE(WIFEXITED(server_status) && WEXITSTATUS(server_status) == 0);
  std::ifstream log_file(log);
  const std::string log_text((std::istreambuf_iterator<char>(log_file)),
                             std::istreambuf_iterator<char>());
  EXPECT_NE(log_text.find("stopped after finish"), std::string::npos) << log_text;
  std::filesystem::remove(log);
}

}  // namespace
}  // namespace speedy::engine
