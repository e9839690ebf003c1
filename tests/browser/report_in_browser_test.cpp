// `speedy report` in a real browser: Debian's chromium, headless, loads the report of a small real
// batch (a few trials, a time cap short enough that some fail, so the gallery has cards). The page
// must render with no console error (its script marks #report-status data-ok="true" once every
// picture decoded; chromium's log has no CONSOLE line), show every number of summary.json as the
// file has it, one gallery card per failed trial, and make a screenshot.
//
//   report_in_browser_test SPEEDY_BINARY SOURCE_DIR
// Exit status 0: passed; 1: failed (each failure printed); 77: skipped, chromium is not installed.

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "browser/browser_session.hpp"
#include "support/test_files.hpp"

using namespace speedy::browser_test;
using speedy::test::readFile;

namespace {

int run(const std::string& command) {
  std::cerr << "+ " << command << "\n";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// summary.json's value at "a.b" (an outcome not in the summary counts 0).
nlohmann::json valueAt(const nlohmann::json& summary, const std::string& key) {
  const std::size_t dot = key.find('.');
  if (dot == std::string::npos) return summary.value(key, nlohmann::json());
  const nlohmann::json& inner = summary.value(key.substr(0, dot), nlohmann::json::object());
  const std::string rest = key.substr(dot + 1);
  if (key.rfind("outcomes.", 0) == 0) return inner.value(rest, nlohmann::json(0));
  return inner.value(rest, nlohmann::json());
}

// How the page must write that value: rates as percent, times in seconds, counts as integers.
std::string expectedText(const std::string& key, const nlohmann::json& value) {
  if (key == "success_rate" || key == "wilson_low" || key == "wilson_high") {
    return fmt::format("{:.1f} %", 100.0 * value.get<double>());
  }
  if (key.rfind("time_to_dock_s.", 0) == 0) {
    return value.is_number() ? fmt::format("{:.1f} s", value.get<double>()) : "–";
  }
  return value.dump();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: report_in_browser_test SPEEDY_BINARY SOURCE_DIR\n";
    return 2;
  }
  const std::string speedy = argv[1];
  const std::filesystem::path source = argv[2];
  const std::string chromium = findChromium();
  if (chromium.empty()) return kSkipped;
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("speedy_browser_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::filesystem::path batch = dir / "batch";
  const std::filesystem::path page = dir / "report.html";

  if (run(fmt::format("{} batch --map {} --trials 4 --jobs 2 --seed 3 --max-time 70 --out {} "
                      ">{}/batch.log 2>&1",
                      speedy, (source / "maps/lab.map").string(), batch.string(), dir.string())) !=
          0 ||
      run(fmt::format("{} report {} --out {} >{}/report.log 2>&1", speedy, batch.string(),
                      page.string(), dir.string())) != 0) {
    std::cerr << readFile(dir / "batch.log") << readFile(dir / "report.log");
    return 1;
  }
  // Virtual time lets the page's script finish.
  const std::string browser = fmt::format("{} {}", chromium, fmt::join(headlessFlags(), " ")) +
                              " --enable-logging=stderr --v=0 --virtual-time-budget=5000";
  const std::string url = "file://" + std::filesystem::absolute(page).string();
  run(fmt::format("{} --dump-dom {} >{}/dom.html 2>{}/chromium.log", browser, url, dir.string(),
                  dir.string()));
  const std::string dom = readFile(dir / "dom.html");
  const std::string log = readFile(dir / "chromium.log");

  // Rendered, no console error.
  check(std::regex_search(dom, std::regex(R"(<p id="report-status" data-ok="true")")),
        "the page's script did not mark it rendered: " +
            dom.substr(std::min(dom.find("report-status"), dom.size()), 200));
  std::stringstream log_lines(log);
  for (std::string line; std::getline(log_lines, line);) {
    check(line.find(":CONSOLE") == std::string::npos, "console message: " + line);
  }

  // Every summary number, as summary.json has it.
  const nlohmann::json summary = nlohmann::json::parse(readFile(batch / "summary.json"));
  std::set<std::string> seen;
  const std::regex number(
      R"~(<span class="num" data-batch="a" data-key="([^"]+)" data-value="([^"]*)">([^<]*)</span>)~");
  for (auto match = std::sregex_iterator(dom.begin(), dom.end(), number);
       match != std::sregex_iterator(); ++match) {
    const std::string key = (*match)[1];
    const nlohmann::json shown = nlohmann::json::parse(std::string((*match)[2]), nullptr, false);
    const nlohmann::json expected = valueAt(summary, key);
    seen.insert(key);
    check(shown == expected, fmt::format("{}: the page holds {}, summary.json {}", key,
                                         shown.dump(), expected.dump()));
    check((*match)[3] == expectedText(key, expected),
          fmt::format("{}: the page shows \"{}\", expected \"{}\"", key, std::string((*match)[3]),
                      expectedText(key, expected)));
  }
  std::vector<std::string> required = {"trials",
                                       "judged",
                                       "errors",
                                       "success_rate",
                                       "wilson_low",
                                       "wilson_high",
                                       "false_docks",
                                       "time_to_dock_s.p50",
                                       "time_to_dock_s.p90",
                                       "time_to_dock_s.max",
                                       "time_to_dock_s.mean"};
  for (const auto& [outcome, count] : summary["outcomes"].items()) {
    required.push_back("outcomes." + outcome);
  }
  for (const std::string& key : required) {
    check(seen.count(key) == 1, "summary.json's " + key + " is not on the page");
  }

  // One gallery card per trial that ran but did not dock, each with its picture.
  std::size_t failed = 0;
  std::stringstream records(readFile(batch / "trials.jsonl"));
  for (std::string line; std::getline(records, line);) {
    const nlohmann::json record = nlohmann::json::parse(line);
    if (record["outcome"] != "DOCKED" && record["outcome"] != "ERROR") ++failed;
  }
  std::size_t cards = 0;
  for (std::size_t at = dom.find("<figure class=\"card\""); at != std::string::npos;
       at = dom.find("<figure class=\"card\"", at + 1)) {
    ++cards;
  }
  check(failed > 0, "no trial failed: the gallery is not tested (lower --max-time)");
  check(cards == failed, fmt::format("{} gallery cards for {} failed trials", cards, failed));
  check(std::regex_search(dom, std::regex(fmt::format(R"(data-pictures="{}")", cards))),
        "the page did not count one decoded picture per card");

  // A screenshot of the page.
  const std::filesystem::path screenshot = dir / "report.png";
  run(fmt::format("{} --window-size=1280,3000 --screenshot={} {} >/dev/null 2>&1", browser,
                  screenshot.string(), url));
  const std::string png = readFile(screenshot);
  check(png.size() > 20000 && png.rfind("\x89PNG", 0) == 0,
        fmt::format("no screenshot ({} bytes at {})", png.size(), screenshot.string()));

  if (failures > 0) {
    std::cerr << failures << " checks failed; the files are in " << dir.string() << "\n";
    return 1;
  }
  std::cout << fmt::format(
      "report of {} trials loaded in chromium: {} summary numbers equal summary.json's, {} "
      "gallery cards, no console message\n",
      summary["trials"].get<int>(), seen.size(), cards);
  std::filesystem::remove_all(dir);
  return 0;
}
