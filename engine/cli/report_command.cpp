// `speedy report`: a batch folder as one self-contained HTML page.

#include <chrono>
#include <iostream>
#include <optional>

#include <fmt/format.h>

#include "cli_util.hpp"
#include "command_registry.hpp"
#include "speedy/engine/html_report.hpp"
#include "speedy/engine/output_folder.hpp"

namespace speedy::cli {
namespace {

struct ReportCommandOptions {
  std::string batch_dir;
  std::string compare_dir;
  std::string out_path;  // empty: BATCH_DIR/report.html
  std::string map_path;
  std::string config_path;
  bool no_replay = false;
};

int runReport(const ReportCommandOptions& options) {
  const engine::BatchFolder batch = engine::readBatchFolder(options.batch_dir);
  std::optional<engine::BatchFolder> compare;
  if (!options.compare_dir.empty()) compare = engine::readBatchFolder(options.compare_dir);
  engine::ReportOptions report;
  report.map_path = options.map_path;
  report.config_path = options.config_path;
  report.replay_failures = !options.no_replay;
  std::optional<Progress> progress;
  const auto start = std::chrono::steady_clock::now();
  if (report.replay_failures) {
    report.on_replay = [&](std::size_t done, std::size_t total) {
      if (!progress) progress.emplace("replaying failed trials", total);
      progress->update(
          done, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    };
  }
  const std::string html = engine::renderHtmlReport(batch, compare ? &*compare : nullptr, report);
  if (progress) progress->finish();
  const std::filesystem::path out = options.out_path.empty()
                                        ? std::filesystem::path(options.batch_dir) / "report.html"
                                        : std::filesystem::path(options.out_path);
  // Whole or not at all: a failure above or here leaves no half-written page.
  engine::writeFileAtomically(out, html);
  std::cout << fmt::format("speedy report: {} trials, {:.1f} % docked; wrote {} ({:.0f} kB)\n",
                           batch.summary["trials"].get<std::size_t>(),
                           100.0 * batch.summary["success_rate"].get<double>(), out.string(),
                           html.size() / 1024.0);
  return 0;
}

const CommandRegistration kRegistration{
    "", [](CLI::App& parent, int& exit_code) {
      auto options = std::make_shared<ReportCommandOptions>();
      CLI::App* command = parent.add_subcommand(
          "report",
          "Write a batch folder's results as one self-contained HTML page (success rate, "
          "outcomes, times, heat maps, the failed trials with their replay commands)");
      command->add_option("batch_dir", options->batch_dir, "Folder of `speedy batch --out`")
          ->required();
      command->add_option("--compare", options->compare_dir,
                          "A second batch folder to set side by side (B against A)");
      command->add_option("--out", options->out_path,
                          "The HTML file to write (default: BATCH_DIR/report.html)");
      command->add_option("--map", options->map_path,
                          "The batch's map, where batch.json's map_path does not reach it (its "
                          "content must be the batch's)");
      addConfigOption(command, options->config_path);
      command->add_flag("--no-replay", options->no_replay,
                        "Do not run the failed trials again for their trajectory pictures (the "
                        "gallery then shows their start and final pose only)");
      command->callback([options, &exit_code] { exit_code = runReport(*options); });
    }};

}  // namespace
}  // namespace speedy::cli
