// A screenshot of a live `speedy` page once it has drawn (for scripts/docs-screenshots.sh): Debian's
// chromium headless (browser_session.hpp) opens URL, waits until the page has shown at least
// MIN_CYCLES cycles (its #status data-cycles; 20 s at most), lets it draw, and writes the PNG.
//
//   page_screenshot URL PNG [MIN_CYCLES]
// Exit status 0: written; 1: no page, no cycles or no screenshot; 77: chromium is not installed.

#include <filesystem>
#include <iostream>
#include <string>

#include "browser/browser_session.hpp"

using namespace speedy::browser_test;

int main(int argc, char** argv) {
  if (argc != 3 && argc != 4) {
    std::cerr << "usage: page_screenshot URL PNG [MIN_CYCLES]\n";
    return 2;
  }
  const std::string url = argv[1];
  const std::filesystem::path png = argv[2];
  const double min_cycles = argc == 4 ? std::stod(argv[3]) : 5.0;
  const std::string chromium = findChromium();
  if (chromium.empty()) return kSkipped;
  const std::filesystem::path log = std::filesystem::path(png).concat(".chromium.log");
  Browser browser(chromium, log);
  if (!browser.ok()) {
    std::cerr << "chromium's DevTools pipe did not answer:\n" << browser.log();
    return 1;
  }
  browser.call("Page.navigate", {{"url", url}});
  double cycles = 0.0;
  for (int tries = 0; tries < 200 && !(cycles >= min_cycles); ++tries) {
    sleepS(0.1);
    cycles = numberIn(pageStatus(browser), "cycles");
  }
  if (!(cycles >= min_cycles)) {
    std::cerr << url << ": the page showed " << cycles << " cycles in 20 s\n";
    return 1;
  }
  sleepS(1.0);  // its drawing, and the camera image
  if (browser.screenshotPng(png).empty()) {
    std::cerr << url << ": no screenshot\n";
    return 1;
  }
  std::filesystem::remove(log);
  for (const std::string& complaint : browser.complaints())
    std::cerr << "browser: " << complaint << "\n";
  return 0;
}
