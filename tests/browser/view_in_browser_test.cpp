// `speedy view` in a real browser: a live simulated trial on lab.map served by the real binary,
// Debian's chromium headless driven over the DevTools protocol on a pipe (--remote-debugging-pipe:
// no driver, no network). The page must log no console message nor throw, show state updates at
// >= 5 per second, load camera images that change, draw the robot where the simulation says it is
// (a pixel probe on a screenshot at the page position of /state.json's true pose), and its pause
// button must stop the simulated clock (and step must advance it by one cycle). The server must
// keep serving after the browser is gone, and end cleanly on SIGTERM. Then `speedy view --replay`
// of a `speedy dock --out --video` folder: its scrubber moves the robot to the row's true pose (a
// pixel probe again) and the camera image with it.
//
//   view_in_browser_test SPEEDY_BINARY SOURCE_DIR [SCREENSHOT_PNG]
// Exit status 0: passed; 1: failed (each failure printed); 77: skipped, chromium is not installed.

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "support/http_client.hpp"
#include "support/test_files.hpp"

extern char** environ;

namespace {

using speedy::test::readFile;
using Clock = std::chrono::steady_clock;

constexpr int kSkipped = 77;
int failures = 0;

void check(bool ok, const std::string& what) {
  if (!ok) {
    ++failures;
    std::cerr << "FAILED: " << what << "\n";
  }
}

std::string onPath(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const std::filesystem::path candidate = std::filesystem::path(dir) / name;
    if (!dir.empty() && ::access(candidate.c_str(), X_OK) == 0) return candidate.string();
  }
  return "";
}

void sleepS(double seconds) { std::this_thread::sleep_for(std::chrono::duration<double>(seconds)); }

// Starts `argv` with stdout and stderr to `log`; the parent's fds `to_child` become the child's
// 3 and 4 when given (chromium's DevTools pipe).
pid_t spawn(const std::vector<std::string>& argv, const std::filesystem::path& log,
            std::optional<std::pair<int, int>> pipe_fds = std::nullopt) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  if (pipe_fds) {
    posix_spawn_file_actions_adddup2(&actions, pipe_fds->first, 3);
    posix_spawn_file_actions_adddup2(&actions, pipe_fds->second, 4);
  }
  std::vector<char*> args;
  for (const std::string& arg : argv) args.push_back(const_cast<char*>(arg.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  if (posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&actions);
  return pid;
}

std::string base64Decode(const std::string& text) {
  static const std::string kAlphabet =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string bytes;
  unsigned bits = 0;
  int count = 0;
  for (const char c : text) {
    const std::size_t value = kAlphabet.find(c);
    if (value == std::string::npos) continue;
    bits = (bits << 6) | static_cast<unsigned>(value);
    count += 6;
    if (count >= 8) {
      count -= 8;
      bytes.push_back(static_cast<char>((bits >> count) & 0xFF));
    }
  }
  return bytes;
}

// The DevTools protocol over chromium's pipe: messages are JSON texts each ended by a NUL.
class DevTools {
 public:
  DevTools(int to_browser, int from_browser) : out_(to_browser), in_(from_browser) {}

  // Sends `method` (to the page's session once attached) and waits for its answer; the events that
  // arrive meanwhile are kept. Empty on timeout or a closed pipe.
  std::optional<nlohmann::json> call(const std::string& method,
                                     nlohmann::json params = nlohmann::json::object(),
                                     double timeout_s = 20.0) {
    nlohmann::json message = {{"id", ++last_id_}, {"method", method}, {"params", params}};
    if (!session_.empty()) message["sessionId"] = session_;
    const std::string text = message.dump() + std::string(1, '\0');
    if (::write(out_, text.data(), text.size()) != static_cast<ssize_t>(text.size())) return {};
    const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (Clock::now() < deadline) {
      for (std::size_t end; (end = buffer_.find('\0')) != std::string::npos;) {
        nlohmann::json reply = nlohmann::json::parse(buffer_.substr(0, end), nullptr, false);
        buffer_.erase(0, end + 1);
        if (reply.value("id", -1) == last_id_) return reply;
        if (reply.contains("method")) events.push_back(reply);
      }
      pollfd ready{in_, POLLIN, 0};
      if (::poll(&ready, 1, 200) <= 0) continue;
      char chunk[1 << 16];
      const ssize_t got = ::read(in_, chunk, sizeof chunk);
      if (got <= 0) return {};
      buffer_.append(chunk, got);
    }
    return {};
  }
  void attach(const std::string& session) { session_ = session; }

  // A page expression's value (awaiting a promise); null when it threw or no answer came.
  nlohmann::json evaluate(const std::string& expression) {
    const auto reply =
        call("Runtime.evaluate",
             {{"expression", expression}, {"returnByValue", true}, {"awaitPromise", true}});
    if (!reply || !reply->contains("result") || (*reply)["result"].contains("exceptionDetails")) {
      return nullptr;
    }
    return (*reply)["result"]["result"].value("value", nlohmann::json());
  }

  std::vector<nlohmann::json> events;

 private:
  int out_;
  int in_;
  int last_id_ = 0;
  std::string session_;
  std::string buffer_;
};

// The page's #status data attributes.
nlohmann::json pageStatus(DevTools& tools) {
  const nlohmann::json text =
      tools.evaluate("JSON.stringify(document.getElementById('status').dataset)");
  return text.is_string() ? nlohmann::json::parse(text.get<std::string>(), nullptr, false)
                          : nlohmann::json();
}

double numberIn(const nlohmann::json& status, const std::string& key) {
  if (!status.is_object() || !status.contains(key) || !status[key].is_string() ||
      status[key].get<std::string>().empty()) {
    return std::nan("");
  }
  return std::stod(status[key].get<std::string>());
}

// Whether the screenshot's pixel at the page point {x, y} is #1565c0, the true pose's fill.
bool isRobotBlue(const cv::Mat& image, const nlohmann::json& point) {
  const int x = static_cast<int>(std::lround(point.value("x", -1.0)));
  const int y = static_cast<int>(std::lround(point.value("y", -1.0)));
  if (x < 0 || y < 0 || x >= image.cols || y >= image.rows) return false;
  const cv::Vec3b pixel = image.at<cv::Vec3b>(y, x);  // BGR
  return std::abs(pixel[0] - 0xc0) < 40 && std::abs(pixel[1] - 0x65) < 40 &&
         std::abs(pixel[2] - 0x15) < 40;
}

nlohmann::json serverState(int port) {
  const speedy::test::HttpReply reply = speedy::test::httpGet(port, "/state.json");
  return reply.status == 200 ? nlohmann::json::parse(reply.body, nullptr, false) : nlohmann::json();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3 && argc != 4) {
    std::cerr << "usage: view_in_browser_test SPEEDY_BINARY SOURCE_DIR [SCREENSHOT_PNG]\n";
    return 2;
  }
  const std::string speedy = argv[1];
  const std::filesystem::path source = argv[2];
  const std::string chromium = onPath("chromium");
  if (chromium.empty()) {
    std::cout << "SKIP: chromium is not installed (Debian's chromium package; "
                 "scripts/install-deps.sh installs it)\n";
    return kSkipped;
  }
  const std::filesystem::path dir = speedy::test::freshDir("view_in_browser");
  const std::filesystem::path screenshot =
      argc == 4 ? std::filesystem::path(argv[3]) : dir / "viewer.png";

  // The live server of a trial on lab.map, at 1x real time, on a port the kernel picks.
  const pid_t server = spawn({speedy, "view", "--map", (source / "maps/lab.map").string(), "--seed",
                              "3", "--listen", "0", "--max-time", "300"},
                             dir / "view.log");
  int port = 0;
  for (int tries = 0; tries < 300 && port == 0; ++tries) {
    std::smatch match;
    const std::string log = readFile(dir / "view.log");
    if (std::regex_search(log, match, std::regex(R"(serving http://127\.0\.0\.1:(\d+)/)"))) {
      port = std::stoi(match[1]);
    }
    if (port == 0) sleepS(0.1);
  }
  if (server < 0 || port == 0) {
    std::cerr << "speedy view did not start:\n" << readFile(dir / "view.log");
    if (server > 0) ::kill(server, SIGKILL);
    return 1;
  }

  int to_browser[2], from_browser[2];
  // Close-on-exec: only the ends dup2()ed to 3 and 4 reach chromium.
  if (::pipe2(to_browser, O_CLOEXEC) != 0 || ::pipe2(from_browser, O_CLOEXEC) != 0) {
    ::kill(server, SIGKILL);
    return 1;
  }
  // The child reads commands from fd 3 and writes to fd 4; the parent keeps the other ends.
  std::vector<std::string> browser_args = {chromium,
                                           "--headless",
                                           "--disable-gpu",
                                           "--remote-debugging-pipe",
                                           "--window-size=1280,1000",
                                           "--hide-scrollbars",
                                           "about:blank"};
  if (::geteuid() == 0) browser_args.insert(browser_args.begin() + 1, "--no-sandbox");
  const pid_t browser =
      spawn(browser_args, dir / "chromium.log", std::pair{to_browser[0], from_browser[1]});
  ::close(to_browser[0]);
  ::close(from_browser[1]);
  DevTools tools(to_browser[1], from_browser[0]);

  const auto stopAll = [&] {
    if (browser > 0) ::kill(browser, SIGKILL);
    if (browser > 0) ::waitpid(browser, nullptr, 0);
    ::kill(server, SIGKILL);
    ::waitpid(server, nullptr, 0);
  };
  const auto target = tools.call("Target.createTarget", {{"url", "about:blank"}});
  const auto attached =
      target ? tools.call("Target.attachToTarget",
                          {{"targetId", (*target)["result"]["targetId"]}, {"flatten", true}})
             : std::nullopt;
  if (!attached || !(*attached)["result"].contains("sessionId")) {
    std::cerr << "chromium's DevTools pipe did not answer:\n" << readFile(dir / "chromium.log");
    stopAll();
    return 1;
  }
  tools.attach((*attached)["result"]["sessionId"]);
  tools.call("Runtime.enable");
  tools.call("Log.enable");
  tools.call("Page.enable");
  tools.call("Page.navigate", {{"url", fmt::format("http://127.0.0.1:{}/", port)}});

  // State updates arrive, at >= 5 per second.
  nlohmann::json status;
  for (int tries = 0; tries < 100 && !(numberIn(status, "cycles") >= 5); ++tries) {
    sleepS(0.2);
    status = pageStatus(tools);
  }
  check(numberIn(status, "cycles") >= 5, "the page got no cycles: " + status.dump());
  const auto wall_0 = Clock::now();
  const double cycles_0 = numberIn(status, "cycles");
  const double changed_0 = numberIn(status, "framesChanged");
  sleepS(3.0);
  status = pageStatus(tools);
  const double wall_s = std::chrono::duration<double>(Clock::now() - wall_0).count();
  const double rate = (numberIn(status, "cycles") - cycles_0) / wall_s;
  check(rate >= 5.0, fmt::format("{:.1f} state updates per second (want >= 5)", rate));
  // The camera image changes.
  const double changed = numberIn(status, "framesChanged") - changed_0;
  check(changed >= 3, fmt::format("{} new camera images in {:.1f} s (want >= 3)", changed, wall_s));

  // Pause stops the simulated clock, on the server and on the page.
  tools.evaluate("document.getElementById('pause').click()");
  for (int tries = 0; tries < 50 && pageStatus(tools).value("paused", "") != "true"; ++tries) {
    sleepS(0.1);
  }
  sleepS(0.5);
  const double paused_t = serverState(port)["cycle"].value("t", -1.0);
  const double page_t = numberIn(pageStatus(tools), "t");
  sleepS(1.5);
  const nlohmann::json paused_state = serverState(port);
  const double still_t = paused_state["cycle"].value("t", -2.0);
  check(paused_t > 0 && paused_t == still_t,
        fmt::format("paused, the simulated clock went on: {} s then {} s", paused_t, still_t));
  check(paused_state["control"].value("paused", false), "the server does not say it is paused");
  check(page_t == paused_t,
        fmt::format("the page shows t {} s, the server {} s", page_t, paused_t));
  // Step runs one cycle (0.1 s).
  tools.evaluate("document.getElementById('step').click()");
  sleepS(1.0);
  const double stepped_t = serverState(port)["cycle"].value("t", -3.0);
  check(std::abs(stepped_t - paused_t - 0.1) < 1e-6,
        fmt::format("step went from {} s to {} s (want one cycle, 0.1 s)", paused_t, stepped_t));

  // The robot is drawn where the simulation says: the true pose's pixel is the true pose's blue.
  const nlohmann::json truth = serverState(port)["cycle"]["true"];
  const nlohmann::json at =
      tools.evaluate(fmt::format("JSON.stringify(speedyView.pagePoint({}, {}))",
                                 truth.value("x", 0.0), truth.value("y", 0.0)));
  const nlohmann::json point =
      at.is_string() ? nlohmann::json::parse(at.get<std::string>(), nullptr, false) : nullptr;
  const auto shot = tools.call("Page.captureScreenshot", {{"format", "png"}});
  const std::string png =
      shot && (*shot).contains("result") ? base64Decode((*shot)["result"].value("data", "")) : "";
  speedy::test::writeFile(screenshot, png);
  const cv::Mat image =
      cv::imdecode(std::vector<unsigned char>(png.begin(), png.end()), cv::IMREAD_COLOR);
  check(!image.empty(), "no screenshot");
  if (!image.empty() && point.is_object()) {
    const int x = static_cast<int>(std::lround(point.value("x", -1.0)));
    const int y = static_cast<int>(std::lround(point.value("y", -1.0)));
    const bool inside = x >= 0 && y >= 0 && x < image.cols && y < image.rows;
    check(inside, fmt::format("the true pose's page point ({}, {}) is off the screenshot", x, y));
    if (inside) {
      const cv::Vec3b pixel = image.at<cv::Vec3b>(y, x);
      check(isRobotBlue(image, point),
            fmt::format("at the true pose ({}, {}) mm, page ({}, {}), the screenshot is "
                        "BGR ({}, {}, {}), not the robot's blue",
                        truth.value("x", 0.0), truth.value("y", 0.0), x, y, pixel[0], pixel[1],
                        pixel[2]));
    }
  } else {
    check(false, "the page did not give the true pose's position: " + at.dump());
  }

  // Resume: the clock goes on.
  tools.evaluate("document.getElementById('pause').click()");
  sleepS(1.0);
  check(serverState(port)["cycle"].value("t", 0.0) > stepped_t, "resume did not restart the clock");

  // Replay: a recorded trial (speedy dock --out --video) with its timeline scrubber. Moving the
  // scrubber moves the robot to that row's true pose (trace.csv), and the camera image follows.
  const std::filesystem::path recorded = dir / "recorded";
  const speedy::test::CommandRun dock = speedy::test::shell(
      fmt::format("{} dock --map {} --seed 3 --max-time 20 --video --out {} 2>&1", speedy,
                  (source / "maps/lab.map").string(), recorded.string()));
  check(dock.status == 0 || dock.status == 2, "speedy dock failed: " + dock.output);
  std::vector<std::pair<double, double>> trace;
  {
    std::stringstream lines(readFile(recorded / "trace.csv"));
    std::string line;
    std::getline(lines, line);
    while (std::getline(lines, line)) {
      std::stringstream fields(line);
      std::vector<std::string> field;
      for (std::string one; std::getline(fields, one, ',');) field.push_back(one);
      if (field.size() > 3) trace.emplace_back(std::stod(field[2]), std::stod(field[3]));
    }
  }
  check(trace.size() > 100, fmt::format("{} trace rows", trace.size()));
  const pid_t replayer = spawn({speedy, "view", "--replay", recorded.string(), "--map",
                                (source / "maps/lab.map").string(), "--listen", "0"},
                               dir / "replay.log");
  int replay_port = 0;
  for (int tries = 0; tries < 300 && replay_port == 0; ++tries) {
    std::smatch match;
    const std::string log = readFile(dir / "replay.log");
    if (std::regex_search(log, match, std::regex(R"(serving http://127\.0\.0\.1:(\d+)/)"))) {
      replay_port = std::stoi(match[1]);
    }
    if (replay_port == 0) sleepS(0.1);
  }
  check(replay_port > 0, "speedy view --replay did not start: " + readFile(dir / "replay.log"));
  if (replay_port > 0 && trace.size() > 100) {
    tools.call("Page.navigate", {{"url", fmt::format("http://127.0.0.1:{}/", replay_port)}});
    sleepS(2.0);
    const std::size_t first = 0, last = trace.size() - 1;
    check(std::hypot(trace[last].first - trace[first].first,
                     trace[last].second - trace[first].second) > 500.0,
          "the recorded robot moved less than 500 mm: the scrubber is not tested");
    std::string previous_frame;
    for (const std::size_t index : {first, last}) {
      tools.evaluate(
          fmt::format("(() => {{ const s = document.getElementById('scrub'); s.value = "
                      "{}; s.dispatchEvent(new Event('input')); }})()",
                      index));
      sleepS(1.0);
      const nlohmann::json shown = pageStatus(tools);
      check(shown.value("index", "") == std::to_string(index),
            fmt::format("the scrubber at {} shows index {}", index, shown.value("index", "")));
      const std::string frame = tools.evaluate("document.getElementById('camera').src").dump();
      check(frame != previous_frame, "the camera image did not follow the scrubber: " + frame);
      previous_frame = frame;
      const nlohmann::json at = tools.evaluate(fmt::format(
          "JSON.stringify(speedyView.pagePoint({}, {}))", trace[index].first, trace[index].second));
      const nlohmann::json point =
          at.is_string() ? nlohmann::json::parse(at.get<std::string>(), nullptr, false) : nullptr;
      const auto replay_shot = tools.call("Page.captureScreenshot", {{"format", "png"}});
      const std::string replay_png = replay_shot && (*replay_shot).contains("result")
                                         ? base64Decode((*replay_shot)["result"].value("data", ""))
                                         : "";
      const cv::Mat replay_image = cv::imdecode(
          std::vector<unsigned char>(replay_png.begin(), replay_png.end()), cv::IMREAD_COLOR);
      check(!replay_image.empty() && point.is_object(), "no replay screenshot or page point");
      if (!replay_image.empty() && point.is_object()) {
        check(isRobotBlue(replay_image, point),
              fmt::format("replay row {}: the robot is not drawn at its true pose ({}, {}) mm",
                          index, trace[index].first, trace[index].second));
      }
    }
  }
  if (replayer > 0) {
    ::kill(replayer, SIGTERM);
    ::waitpid(replayer, nullptr, 0);
  }

  // No console message, no exception, no error in the browser's log.
  for (const nlohmann::json& event : tools.events) {
    const std::string method = event.value("method", "");
    const bool bad =
        method == "Runtime.exceptionThrown" || method == "Runtime.consoleAPICalled" ||
        (method == "Log.entryAdded" && event["params"]["entry"].value("level", "") != "verbose" &&
         event["params"]["entry"].value("level", "") != "info");
    check(!bad, "browser message: " + event.dump().substr(0, 600));
  }

  // The browser goes away; the server keeps serving, and ends cleanly on SIGTERM.
  ::kill(browser, SIGKILL);
  ::waitpid(browser, nullptr, 0);
  sleepS(1.5);
  check(speedy::test::httpGet(port, "/scene.json").status == 200,
        "the server stopped answering after chromium");
  ::kill(server, SIGTERM);
  int server_status = 0;
  ::waitpid(server, &server_status, 0);
  check(WIFEXITED(server_status) && WEXITSTATUS(server_status) == 0,
        "speedy view did not exit 0 on SIGTERM:\n" + readFile(dir / "view.log"));

  if (failures > 0) {
    std::cerr << failures << " checks failed; the files are in " << dir.string() << "\n";
    return 1;
  }
  std::cout << fmt::format(
      "speedy view in chromium: {:.1f} state updates/s, {} camera images changed in {:.1f} s, the "
      "robot drawn at its true pose, pause held the clock at {} s, step moved it to {} s, no "
      "console message\n",
      rate, changed, wall_s, paused_t, stepped_t);
  std::filesystem::remove_all(dir);
  return 0;
}
