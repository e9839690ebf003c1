#include "speedy/engine/trial_backend.hpp"

#include <stdexcept>

#include "speedy/controller/docking_controller.hpp"
#include "speedy/robot/random_stream.hpp"

namespace speedy::engine {

LightingMode parseLightingMode(const std::string& text) {
  if (text == "nominal") return LightingMode::kNominal;
  if (text == "random") return LightingMode::kRandom;
  throw std::invalid_argument("unknown lighting mode '" + text + "' (expected nominal or random)");
}

std::string toString(LightingMode mode) {
  return mode == LightingMode::kNominal ? "nominal" : "random";
}

namespace {

// Empty until registerSimulator: a function's static, so that a registration made during another
// file's static initialisation finds it constructed.
SimulatorHooks& registeredSimulator() {
  static SimulatorHooks hooks;
  return hooks;
}

}  // namespace

void registerSimulator(const SimulatorHooks& hooks) { registeredSimulator() = hooks; }

const SimulatorHooks& simulator() {
  const SimulatorHooks& hooks = registeredSimulator();
  if (hooks.open == nullptr || hooks.sample_start == nullptr) {
    throw std::invalid_argument(
        "--robot sim: this speedy is the robot-only build (SPEEDY_WITH_SIM=OFF), without the "
        "simulator; give --robot serial:DEVICE[@BAUD] or tcp:HOST[:PORT]");
  }
  return hooks;
}

std::unique_ptr<TrialBackend> openTrialBackend(const BackendSpec& spec, const TrialSetup& setup) {
  if (spec.allSimulated()) return simulator().open(setup);
  return openRobotBackend(spec, setup);
}

TrialResult runTrial(TrialBackend& backend, const TrialSettings& settings) {
  controller::ControllerConfig controller_config = settings.controller;
  controller_config.random_seed = robot::deriveSeed(settings.seed, "controller");
  controller::DockingController controller(controller_config);
  LoopOptions options;
  options.limits = settings.limits;
  options.keep_trace = settings.keep_trace;
  options.on_cycle = settings.on_cycle;
  options.interrupted = [&backend] { return backend.interrupted(); };
  options.interruption_detail = [&backend] { return backend.interruptionDetail(); };
  TrialResult result = runDockingLoop(backend.base(), backend.vision(), controller, backend.dock(),
                                      backend.truth(), options);
  backend.endSession(result.controller_declared_docked);
  return result;
}

}  // namespace speedy::engine
