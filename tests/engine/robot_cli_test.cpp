// What the laptop on the robot runs, through the real `speedy` binary, in both builds (the
// robot-only one has no other CLI test): `speedy vision-server` on a file camera and `speedy dock
// --robot tcp:... --vision tcp:...` driving a kinematic Pioneer behind the protocol server
// (hw::PioneerServer), with no simulator anywhere.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "hw/link_fixtures.hpp"
#include "speedy/hw/pioneer_server.hpp"
#include "speedy/hw/tcp_stream.hpp"
#include "support/child_process.hpp"
#include "support/http_client.hpp"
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
  std::vector<hw::testing::KinematicPioneer::Applied> applied() const { return robot_.log(); }

 private:
  hw::testing::KinematicPioneer robot_;
  std::unique_ptr<hw::PioneerServer> server_;
  int port_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// `speedy vision-server --camera file:kFrame --port PORT --exit-on-finish`, its output in `log`.
std::unique_ptr<test::ChildProcess> startVisionServer(int port, const std::filesystem::path& log) {
  return std::make_unique<test::ChildProcess>(
      std::vector<std::string>{"vision-server", "--camera", "file:" + kFrame, "--port",
                               std::to_string(port), "--exit-on-finish"},
      log);
}

// A TCP port nothing listens on now: the kernel's pick for a listener that is then closed.
int freePort() { return hw::TcpListener("127.0.0.1", 0).port(); }

TEST(RobotCli, DockDrivesAPioneerOverTcpWithTheVisionServer) {
  ServedPioneer pioneer({6900, 1000, 135});
  const int vision_port = freePort();
  const std::filesystem::path log = test::freshPath("speedy_robot_cli_vision.log");
  const std::unique_ptr<test::ChildProcess> server = startVisionServer(vision_port, log);
  ASSERT_GT(server->pid(), 0) << "cannot start " << kSpeedy;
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
  EXPECT_FALSE(server->waitFor(std::chrono::seconds(1)).has_value())
      << "the vision server ended: the dock sent \"2\" without having docked";
  std::filesystem::remove(log);
}

TEST(RobotCli, DockViewOnARobotHasOnlyStopAndItStopsTheRobot) {
  ServedPioneer pioneer({6900, 1000, 135});
  const std::filesystem::path log = test::freshPath("speedy_robot_cli_view.log");
  test::ChildProcess dock({"dock", "--map", kLabMap, "--robot", pioneer.spec(), "--camera",
                           "file:" + kFrame, "--view", "0", "--max-time", "60", "--json"},
                          log);
  ASSERT_GT(dock.pid(), 0) << "cannot start " << kSpeedy;

  // The viewer's address is the first thing the dock says.
  const auto started = std::chrono::steady_clock::now();
  const std::string port_text = dock.waitForOutput(
      std::regex(R"(viewer on http://127\.0\.0\.1:(\d+)/)"), std::chrono::seconds(20));
  ASSERT_FALSE(port_text.empty()) << dock.output();
  const int port = std::stoi(port_text);
  const nlohmann::json scene = nlohmann::json::parse(test::httpGet(port, "/scene.json").body);
  EXPECT_EQ(scene["mode"], "robot");
  EXPECT_EQ(scene["controls"], nlohmann::json::array({"stop"}));

  // The robot is driven before anything is pressed.
  while (pioneer.stats().motion_commands < 20 &&
         std::chrono::steady_clock::now() - started < std::chrono::seconds(30)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_GE(pioneer.stats().motion_commands, 20u);
  // Nothing but STOP: every simulated run's control is refused, and moves nothing.
  for (const char* control :
       {"/control/pause", "/control/resume", "/control/step", "/control/speed?x=2",
        "/control/restart", "/control/drop?x=6000&y=1000&heading=0",
        "/control/lighting?mode=random"}) {
    const test::HttpReply reply = test::httpPost(port, control);
    EXPECT_EQ(reply.status, 403) << control << ": " << reply.body;
    EXPECT_NE(reply.body.find("only STOP"), std::string::npos) << reply.body;
  }
  EXPECT_EQ(test::httpPost(port, "/control/stop?now=1").status, 400);

  const std::size_t applied_before_stop = pioneer.applied().size();
  const test::HttpReply stop = test::httpPost(port, "/control/stop");
  EXPECT_EQ(stop.status, 200) << stop.body;
  const std::optional<int> exited = dock.waitFor(std::chrono::seconds(10));
  ASSERT_TRUE(exited.has_value()) << "the dock did not end after STOP: " << dock.output();
  EXPECT_EQ(WEXITSTATUS(*exited), 2);
  const std::string said = dock.output();
  const nlohmann::json result =
      nlohmann::json::parse(said.substr(said.rfind("\n{") + 1), nullptr, false);
  ASSERT_FALSE(result.is_discarded()) << said;
  EXPECT_EQ(result["outcome"], "INTERRUPTED");
  EXPECT_NE(result["detail"].get<std::string>().find("both wheels at rest"), std::string::npos)
      << result["detail"];

  // From the press on: at most the one cycle's commands already on their way, then STOP and
  // nothing that moves the robot.
  const auto applied = pioneer.applied();
  ASSERT_GE(applied.size(), applied_before_stop);
  const auto pressed = applied.begin() + static_cast<std::ptrdiff_t>(applied_before_stop);
  const auto first_stop = std::find_if(pressed, applied.end(), [](const auto& entry) {
    return entry.command.kind == robot::CommandKind::kStop;
  });
  ASSERT_NE(first_stop, applied.end()) << "no STOP reached the robot";
  EXPECT_LE(std::distance(pressed, first_stop), 3) << "STOP came later than the next cycle";
  for (auto entry = first_stop; entry != applied.end(); ++entry) {
    const robot::CommandKind kind = entry->command.kind;
    EXPECT_TRUE(kind == robot::CommandKind::kStop || kind == robot::CommandKind::kDisableMotors ||
                kind == robot::CommandKind::kPulse)
        << robot::describe(entry->command) << " after STOP";
  }
  std::filesystem::remove(log);
}

}  // namespace
}  // namespace speedy::engine
