// `speedy bench trial`: how fast whole trials run (camera, vision and controller at the controller's
// cycle), how throughput scales from one worker process to two, the workers' peak memory, and
// where a cycle's time goes (one worker).
//
// The breakdown is timed at the trial's seams: the backend's robot base (physics and sonar: the
// simulator's nextStatus() steps the world and casts the sonar in one call) and vision source
// (grab and detection) are wrapped by timers, the webcam's rendering and sensor effects come from
// render::cameraTimesOnThisThread(), detection is the vision's time less the webcam's, and the
// controller (with the loop's own bookkeeping) is the rest of the trial's time. Under the navigate
// profile the controller's share is split further by the navigator's own clocks
// (controller::nav::navigatorTimesOnThisThread(), the thread's CPU time around the localizer's and
// the planner's calls): what map-based navigation costs a cycle.

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <map>
#include <memory>
#include <stdexcept>

#include <fmt/format.h>

#include "cli_util.hpp"
#include "command_registry.hpp"
#include "speedy/controller/nav/map_navigator.hpp"
#include "speedy/engine/config.hpp"
#include "speedy/engine/sim_trial.hpp"
#include "speedy/engine/worker_pool.hpp"
#include "speedy/render/sim_camera.hpp"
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
  std::string profile = "improved";
  bool start_known = false;
};

// Seconds of the trial's parts, summed over trials.
struct CycleParts {
  double robot_base_s = 0.0;  // physics and sonar
  double render_s = 0.0;
  double effects_s = 0.0;
  double detection_s = 0.0;
  double controller_s = 0.0;  // and the trial loop
  double cycles = 0.0;
  // Within the controller's share: the navigate profile's navigator (NavigatorTimes).
  double localizer_s = 0.0;
  double planner_s = 0.0;
  double navigator_s = 0.0;
  double navigator_setup_s = 0.0;
  // Navigator cycles by the localizer's and planner's CPU time in them, whole microseconds.
  std::map<std::uint64_t, std::uint64_t> cycle_cost_us_counts;

  void add(const CycleParts& other) {
    robot_base_s += other.robot_base_s;
    render_s += other.render_s;
    effects_s += other.effects_s;
    detection_s += other.detection_s;
    controller_s += other.controller_s;
    cycles += other.cycles;
    localizer_s += other.localizer_s;
    planner_s += other.planner_s;
    navigator_s += other.navigator_s;
    navigator_setup_s += other.navigator_setup_s;
    for (const auto& [cost_us, count] : other.cycle_cost_us_counts) {
      cycle_cost_us_counts[cost_us] += count;
    }
  }

  // The 95th percentile of the navigator cycles' localizer and planner time (us); 0 without any.
  double cycleCostP95Us() const {
    std::uint64_t total = 0;
    for (const auto& entry : cycle_cost_us_counts) total += entry.second;
    const auto rank = static_cast<std::uint64_t>(std::ceil(0.95 * static_cast<double>(total)));
    std::uint64_t seen = 0;
    for (const auto& [cost_us, count] : cycle_cost_us_counts) {
      seen += count;
      if (seen >= rank) return static_cast<double>(cost_us);
    }
    return 0.0;
  }
};

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

double threadCpuSeconds() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + static_cast<double>(now.tv_nsec) * 1e-9;
}

class TimedBase : public robot::RobotBase {
 public:
  TimedBase(robot::RobotBase& base, CycleParts& parts) : base_(base), parts_(parts) {}
  robot::StatusUpdate nextStatus() override {
    const double start_s = threadCpuSeconds();
    robot::StatusUpdate update = base_.nextStatus();
    parts_.robot_base_s += threadCpuSeconds() - start_s;
    parts_.cycles += 1.0;
    return update;
  }
  void send(const robot::MotionCommand& command) override {
    const double start_s = threadCpuSeconds();
    base_.send(command);
    parts_.robot_base_s += threadCpuSeconds() - start_s;
  }
  std::string name() const override { return base_.name(); }

 private:
  robot::RobotBase& base_;
  CycleParts& parts_;
};

// Adds the vision's time to `vision_s` (the webcam's share is split off after the trial).
class TimedVision : public robot::VisionSource {
 public:
  TimedVision(robot::VisionSource& vision, double& vision_s)
      : vision_(vision), vision_s_(vision_s) {}
  robot::Observation latest(robot::Landmark landmark) override {
    const double start_s = threadCpuSeconds();
    robot::Observation observation = vision_.latest(landmark);
    vision_s_ += threadCpuSeconds() - start_s;
    return observation;
  }
  robot::ObservationPair latestBoth() override {
    const double start_s = threadCpuSeconds();
    robot::ObservationPair pair = vision_.latestBoth();
    vision_s_ += threadCpuSeconds() - start_s;
    return pair;
  }
  void endSession() override { vision_.endSession(); }
  std::string lastError() const override { return vision_.lastError(); }
  std::string name() const override { return vision_.name(); }

 private:
  robot::VisionSource& vision_;
  double& vision_s_;
};

class TimedBackend : public engine::TrialBackend {
 public:
  TimedBackend(std::unique_ptr<engine::TrialBackend> backend, CycleParts& parts, double& vision_s)
      : backend_(std::move(backend)),
        base_(backend_->base(), parts),
        vision_(backend_->vision(), vision_s) {}
  robot::RobotBase& base() override { return base_; }
  controller::VisionSource& vision() override { return vision_; }
  engine::TruthFn truth() override { return backend_->truth(); }
  const world::DockStation* dock() const override { return backend_->dock(); }
  bool interrupted() const override { return backend_->interrupted(); }
  void endSession(bool controller_declared_docked) override {
    backend_->endSession(controller_declared_docked);
  }

 private:
  std::unique_ptr<engine::TrialBackend> backend_;
  TimedBase base_;
  TimedVision vision_;
};

// One of a worker's trials, on `runner` as a batch runs it, its backend timed.
engine::TrialResult runTimed(engine::SimTrialRunner& runner, const engine::SimTrialConfig& config,
                             CycleParts& parts) {
  const double start_s = threadCpuSeconds();
  const render::CameraTimes camera_before = render::cameraTimesOnThisThread();
  double vision_s = 0.0;
  const double base_before_s = parts.robot_base_s;
  const controller::nav::NavigatorTimes navigator_before =
      controller::nav::navigatorTimesOnThisThread();
  engine::TrialResult result =
      runner.run(config, [&](std::unique_ptr<engine::TrialBackend> backend) {
        return std::make_unique<TimedBackend>(std::move(backend), parts, vision_s);
      });
  const double trial_s = threadCpuSeconds() - start_s;
  const render::CameraTimes camera_after = render::cameraTimesOnThisThread();
  const double render_s = camera_after.render_s - camera_before.render_s;
  const double effects_s = camera_after.effects_s - camera_before.effects_s;
  parts.render_s += render_s;
  parts.effects_s += effects_s;
  parts.detection_s += vision_s - render_s - effects_s;
  parts.controller_s += trial_s - vision_s - (parts.robot_base_s - base_before_s);
  const controller::nav::NavigatorTimes navigator_after =
      controller::nav::navigatorTimesOnThisThread();
  parts.localizer_s += navigator_after.localizer_s - navigator_before.localizer_s;
  parts.planner_s += navigator_after.planner_s - navigator_before.planner_s;
  parts.navigator_s += navigator_after.navigator_s - navigator_before.navigator_s;
  parts.navigator_setup_s += navigator_after.setup_s - navigator_before.setup_s;
  for (std::size_t cost_us = 0; cost_us < navigator_after.cycle_cost_us_histogram.size();
       ++cost_us) {
    const std::uint64_t count = navigator_after.cycle_cost_us_histogram[cost_us] -
                                navigator_before.cycle_cost_us_histogram[cost_us];
    if (count > 0) parts.cycle_cost_us_counts[cost_us] += count;
  }
  return result;
}

nlohmann::json toJson(const CycleParts& parts) {
  const double cycles = std::max(1.0, parts.cycles);
  const auto us = [cycles](double seconds) { return seconds / cycles * 1e6; };
  return {{"cycles", parts.cycles},
          {"physics_sonar_us", us(parts.robot_base_s)},
          {"render_us", us(parts.render_s)},
          {"effects_us", us(parts.effects_s)},
          {"detection_us", us(parts.detection_s)},
          {"controller_us", us(parts.controller_s)},
          {"localizer_us", us(parts.localizer_s)},
          {"planner_us", us(parts.planner_s)},
          {"localizer_planner_p95_us", parts.cycleCostP95Us()},
          {"navigator_us", us(parts.navigator_s)},
          {"navigator_setup_us", us(parts.navigator_setup_s)},
          {"cycle_cost_us_counts", parts.cycle_cost_us_counts}};
}

CycleParts cyclePartsFromJson(const nlohmann::json& json) {
  CycleParts parts;
  parts.cycles = json.at("cycles").get<double>();
  const double cycles_s = parts.cycles * 1e-6;
  parts.robot_base_s = json.at("physics_sonar_us").get<double>() * cycles_s;
  parts.render_s = json.at("render_us").get<double>() * cycles_s;
  parts.effects_s = json.at("effects_us").get<double>() * cycles_s;
  parts.detection_s = json.at("detection_us").get<double>() * cycles_s;
  parts.controller_s = json.at("controller_us").get<double>() * cycles_s;
  parts.localizer_s = json.at("localizer_us").get<double>() * cycles_s;
  parts.planner_s = json.at("planner_us").get<double>() * cycles_s;
  parts.navigator_s = json.at("navigator_us").get<double>() * cycles_s;
  parts.navigator_setup_s = json.at("navigator_setup_us").get<double>() * cycles_s;
  parts.cycle_cost_us_counts =
      json.at("cycle_cost_us_counts").get<std::map<std::uint64_t, std::uint64_t>>();
  return parts;
}

struct Throughput {
  double sim_s = 0.0;
  double wall_s = 0.0;
  double peak_rss_mb = 0.0;
  CycleParts parts;
  double factor() const { return wall_s > 0.0 ? sim_s / wall_s : 0.0; }
};

// The key of the benchmark's own timings in a worker's record.
constexpr const char* kPartsKey = "bench_cycle_parts";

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
  const controller::Profile profile = controller::parseProfile(options.profile);
  Throughput throughput;
  const auto start = std::chrono::steady_clock::now();
  throughput.peak_rss_mb =
      engine::runInWorkers(
          indices, {jobs},
          [&] {
            runner = std::make_unique<engine::SimTrialRunner>(map, engine::cameraModel(config));
            controller::nav::timeNavigatorsOnThisThread(true);
          },
          [&](std::uint64_t index) {
            engine::SimTrialConfig trial = engine::batchTrialConfig(
                map, floor, 7, index, profile, lighting, limits, config, realism);
            trial.start_known = options.start_known;
            CycleParts parts;
            nlohmann::json record = engine::toJson(runTimed(*runner, trial, parts));
            record[kPartsKey] = toJson(parts);
            return record;
          },
          [&](const nlohmann::json& record) {
            if (record.value("outcome", "") == "ERROR") {
              throw std::runtime_error("a benchmark trial failed: " +
                                       record.value("error", std::string()));
            }
            throughput.sim_s += record["sim_time_s"].get<double>();
            throughput.parts.add(cyclePartsFromJson(record.at(kPartsKey)));
          })
          .peak_worker_rss_mb;
  throughput.wall_s = secondsSince(start);
  return throughput;
}

// The parts of a measurement as the command prints them (the cycles' cost counts left out).
nlohmann::json printedParts(const CycleParts& parts) {
  nlohmann::json json = toJson(parts);
  json.erase("cycle_cost_us_counts");
  return json;
}

int runBenchTrial(const BenchTrialOptions& options) {
  if (options.start_known &&
      controller::parseProfile(options.profile) != controller::Profile::kNavigate) {
    throw std::invalid_argument(
        "--start-known: only the navigate profile is told its start pose "
        "(--profile " +
        options.profile + " never is)");
  }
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
                                {"cycle_parts_1_worker", printedParts(one.parts)},
                                {"lighting", options.lighting},
                                {"realism", options.realism.mode},
                                {"profile", options.profile},
                                {"start_known", options.start_known},
                                {"config_hash", engine::configHash(config)}}
                     .dump()
              << std::endl;
  } else {
    std::cout << fmt::format("bench trial: {} trials ({:.0f} s simulated) on {}, profile {}{}\n",
                             options.trials, one.sim_s, options.map_path, options.profile,
                             options.start_known ? " (start known)" : "");
    std::cout << fmt::format("  one worker:  {:.0f}x real time (target >= 250x)\n", one.factor());
    std::cout << fmt::format("  two workers: {:.0f}x real time, scaling {:.2f}x (target >= 1.8x)\n",
                             two.factor(), scaling);
    std::cout << fmt::format("  peak memory per worker: {:.0f} MB (target < 150 MB)\n",
                             peak_rss_mb);
    const nlohmann::json parts = printedParts(one.parts);
    std::cout << fmt::format(
        "  per cycle (one worker, {:.0f} cycles), us: physics and sonar {:.0f}, render {:.0f}, "
        "effects {:.0f}, detection {:.0f}, controller {:.0f}\n",
        one.parts.cycles, parts["physics_sonar_us"].get<double>(), parts["render_us"].get<double>(),
        parts["effects_us"].get<double>(), parts["detection_us"].get<double>(),
        parts["controller_us"].get<double>());
    if (controller::parseProfile(options.profile) == controller::Profile::kNavigate) {
      std::cout << fmt::format(
          "  navigator per cycle (within the controller), us: localizer {:.1f}, planner {:.1f} "
          "(together p95 {:.0f}; target: mean <= 100), whole navigator {:.1f}, its setup {:.1f}\n",
          parts["localizer_us"].get<double>(), parts["planner_us"].get<double>(),
          parts["localizer_planner_p95_us"].get<double>(), parts["navigator_us"].get<double>(),
          parts["navigator_setup_us"].get<double>());
    }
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
          ->check(positiveWholeNumber())
          ->capture_default_str();
      command
          ->add_option("--max-time", options->max_time_s,
                       "Cap on each trial's simulated time, seconds")
          ->check(positiveNumber())
          ->capture_default_str();
      command->add_flag("--json", options->json, "Print one JSON object");
      addLightingOption(command, options->lighting, "Lighting of every trial");
      addRealismOptions(command, options->realism);
      addConfigOption(command, options->config_path);
      addProfileOptions(command, options->profile, options->start_known, "each trial's start pose");
      command->callback([options, &exit_code] { exit_code = runBenchTrial(*options); });
    }};

}  // namespace
}  // namespace speedy::cli
