// `speedy bench trial`: how fast whole trials run (camera, vision and controller at the controller's
// cycle), how throughput scales from one worker process to two, and the workers' peak memory.

#include <chrono>
#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "cli_util.hpp"
#include "command_registry.hpp"
#include "speedy/engine/config.hpp"
#include "speedy/engine/sim_trial.hpp"
#include "speedy/engine/worker_pool.hpp"
#include "speedy/world/map_loader.hpp"

namespace speedy::cli {
namespace {

struct BenchTrialOptions {
  std::string map_path;
  // Trials differ in length: with few of them two workers wait on the longest, and the scaling
  // measured says more about the draw than about the workers (8 trials gave 1.76 to 1.99).
  std::uint64_t trials = 40;
  double max_time_s = 120.0;
  bool json = false;
  std::string lighting = "nominal";
  RealismOptions realism;
  std::string config_path;
};

struct Throughput {
  double sim_s = 0.0;
  double wall_s = 0.0;
  double peak_rss_mb = 0.0;
  double factor() const { return wall_s > 0.0 ? sim_s / wall_s : 0.0; }
};

Throughput measure(const world::LabMap& map, const engine::Config& config,
                   const BenchTrialOptions& options, int jobs) {
  std::vector<std::uint64_t> indices;
  for (std::uint64_t i = 0; i < options.trials; ++i) indices.push_back(i);
  engine::TrialLimits limits;
  limits.max_time_s = options.max_time_s;
  std::unique_ptr<engine::SimTrialRunner> runner;
  const world::ReachableFloor floor = world::reachableFromHome(map);
  const engine::LightingMode lighting = engine::parseLightingMode(options.lighting);
  const engine::RealismPlan realism = realismPlan(options.realism);
  Throughput throughput;
  const auto start = std::chrono::steady_clock::now();
  throughput.peak_rss_mb =
      engine::runInWorkers(
          indices, {jobs},
          [&] {
            runner = std::make_unique<engine::SimTrialRunner>(map, engine::cameraModel(config));
          },
          [&](std::uint64_t index) {
            const engine::SimTrialConfig trial =
                engine::batchTrialConfig(map, floor, 7, index, controller::Profile::kImproved,
                                         lighting, limits, config, realism);
            return engine::toJson(runner->run(trial));
          },
          [&](const nlohmann::json& record) {
            if (record.value("outcome", "") == "ERROR") {
              throw std::runtime_error("a benchmark trial failed: " +
                                       record.value("error", std::string()));
            }
            throughput.sim_s += record["sim_time_s"].get<double>();
          })
          .peak_worker_rss_mb;
  throughput.wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return throughput;
}

int runBenchTrial(const BenchTrialOptions& options) {
  const engine::Config config = engine::loadConfigOrDefaults(options.config_path);
  const world::LabMap map = world::loadMap(options.map_path);
  const Throughput one = measure(map, config, options, 1);
  const Throughput two = measure(map, config, options, 2);
  const double scaling = one.factor() > 0.0 ? two.factor() / one.factor() : 0.0;
  const double peak_rss_mb = std::max(one.peak_rss_mb, two.peak_rss_mb);
  if (options.json) {
    std::cout << nlohmann::json{{"realtime_factor", one.factor()},
                                {"realtime_factor_2_workers", two.factor()},
                                {"scaling_2_workers", scaling},
                                {"peak_rss_mb", peak_rss_mb},
                                {"trials", options.trials},
                                {"sim_seconds", one.sim_s},
                                {"wall_seconds_1_worker", one.wall_s},
                                {"wall_seconds_2_workers", two.wall_s},
                                {"lighting", options.lighting},
                                {"realism", options.realism.mode},
                                {"config_hash", engine::configHash(config)}}
                     .dump()
              << std::endl;
  } else {
    std::cout << fmt::format("bench trial: {} trials ({:.0f} s simulated) on {}\n", options.trials,
                             one.sim_s, options.map_path);
    std::cout << fmt::format("  one worker:  {:.0f}x real time (target >= 250x)\n", one.factor());
    std::cout << fmt::format("  two workers: {:.0f}x real time, scaling {:.2f}x (target >= 1.8x)\n",
                             two.factor(), scaling);
    std::cout << fmt::format("  peak memory per worker: {:.0f} MB (target < 150 MB)\n",
                             peak_rss_mb);
  }
  return 0;
}

const CommandRegistration kRegistration{
    "bench", [](CLI::App& parent, int& exit_code) {
      auto options = std::make_shared<BenchTrialOptions>();
      options->map_path = defaultMapPath().string();
      CLI::App* command = parent.add_subcommand(
          "trial", "Whole-trial speed, 1-to-2-worker scaling and peak memory");
      command->add_option("--map", options->map_path, "ARIA .map file")->capture_default_str();
      command->add_option("--trials", options->trials, "Trials per measurement")
          ->check(CLI::PositiveNumber)
          ->capture_default_str();
      command
          ->add_option("--max-time", options->max_time_s,
                       "Cap on each trial's simulated time, seconds")
          ->check(CLI::PositiveNumber)
          ->capture_default_str();
      command->add_flag("--json", options->json, "Print one JSON object");
      command->add_option("--lighting", options->lighting, "Lighting of every trial")
          ->check(CLI::IsMember({"nominal", "random"}))
          ->capture_default_str();
      addRealismOptions(command, options->realism);
      addConfigOption(command, options->config_path);
      command->callback([options, &exit_code] { exit_code = runBenchTrial(*options); });
    }};

}  // namespace
}  // namespace speedy::cli
