// Built only with the simulator (SPEEDY_WITH_SIM): registers the in-process simulated trial with
// the backend factory (trial_backend.hpp), which is in the engine's robot part and never links it.
// `speedy dock --robot sim` (the default) runs it; a robot-only `speedy` has no such file.

#include "speedy/engine/sim_trial.hpp"

namespace speedy::cli {
namespace {

[[maybe_unused]] const bool kRegistered = [] {
  engine::registerSimulator({&engine::openSimulatedBackend, &engine::sampleStartPose});
  return true;
}();

}  // namespace
}  // namespace speedy::cli
