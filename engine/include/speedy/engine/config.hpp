#pragma once
// The configuration file: every parameter a run may change without recompiling, read strictly
// from TOML. The defaults stay in code (each parameter struct's own initialisers); the file names
// only what differs, and a file with one key is as valid as the full `config/speedy.toml`, which
// `speedy config --print-defaults` writes.
//
// Sections (config_sections.cpp holds the one table of keys, units, ranges and comments; reading,
// printing and hashing all go through it):
//   [robot]                     robot::Pioneer1Params (not the sonar mounts)
//   [camera.intrinsics], [camera.distortion], [camera.mount]
//                               robot::CameraParams, checked as a whole by robot::CameraModel
//   [detector]                  controller::vision::DetectorParams (its scalar fields) and
//                               DetectorTapeColours (the tape colours of `calibrate tape`)
//   [detector.seed]             controller::vision::SeedDetectorParams (--detector seed)
//   [controller]                the improved profile's controller::ProfileSettings
//   [controller.stall_recover]  controller::StallRecoverParams
//   [controller.avoid_front]    controller::AvoidFrontParams
//   [controller.navigate.localizer], [controller.navigate.planner],
//   [controller.navigate.follow_path]
//                               the navigate profile's controller::nav::NavigatorParams: its
//                               LocalizerParams, PlannerParams and FollowPathParams
//   [sim]                       world::SimConfig (physics, traction, sensor noise)
//   [link.robot]                hw::PioneerClientConfig's timings (serial / TCP)
//   [link.vision]               hw::VisionClientConfig's timings
//   [lighting]                  render::RandomLightingRanges (what `--lighting random` draws)
//   [realism.sim]               world::SimRealismRanges (what `--realism randomized` draws for
//                               the simulated robot and sonar)
//   [realism.camera]            render::CameraRealismRanges (... for the webcam)
//   [realism.scene]             render::SceneRealismRanges (... for the floor and the tape)
//
// Strict: an unknown section or key, a value of the wrong type, or one outside its range is a
// ConfigError naming the file, the line and the key.

#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "speedy/controller/avoid_front.hpp"
#include "speedy/controller/docking_controller.hpp"
#include "speedy/controller/profiles.hpp"
#include "speedy/controller/stall_recover.hpp"
#include "speedy/controller/vision/landmark_detector.hpp"
#include "speedy/controller/vision/seed_detector.hpp"
#include "speedy/engine/realism.hpp"
#include "speedy/hw/pioneer_client.hpp"
#include "speedy/hw/vision_client.hpp"
#include "speedy/render/lighting.hpp"
#include "speedy/robot/camera_model.hpp"
#include "speedy/robot/pioneer1.hpp"
#include "speedy/world/sim_world.hpp"

namespace speedy::engine {

struct ControllerSection {
  // The `improved` profile's settings; the `seed` profile is the original listing and is not
  // configurable (controller::settingsFor(kSeed)).
  controller::ProfileSettings improved = controller::settingsFor(controller::Profile::kImproved);
  controller::StallRecoverParams stall_recover;
  controller::AvoidFrontParams avoid_front;
  // The navigate profile's localizer, planner and path following (the other profiles ignore it).
  controller::nav::NavigatorParams navigate;
};

struct LinkSection {
  // Its `params` member is not read: pioneerClientConfig() fills it from Config::robot.
  hw::PioneerClientConfig robot;
  // Only the timings and the polling mode are read; host and port come from the --vision option.
  hw::VisionClientConfig vision;
};

// The tapes' colours as the webcam sees them in the light in which the floor has [detector]'s
// floor_colour (`speedy calibrate tape` measures all three in the same frames). A colour that is
// set replaces the map's Color= (SpeedyGreenTape / SpeedyYellowTape); unset ("map" in the file),
// the map's is kept.
struct DetectorTapeColours {
  std::optional<world::RgbColor> green;
  std::optional<world::RgbColor> yellow;
};

struct Config {
  robot::Pioneer1Params robot = robot::pioneer1();
  // What the robot believes its webcam to be: the detector, the controller's coverage map and the
  // renderer's nominal camera use it (cameraModel()).
  robot::CameraParams camera;
  controller::vision::DetectorParams detector;
  DetectorTapeColours detector_tapes;  // [detector] too
  controller::vision::SeedDetectorParams seed_detector;
  ControllerSection controller;
  // Its `robot` member is not read: simConfig() fills it from Config::robot.
  world::SimConfig sim;
  LinkSection link;
  render::RandomLightingRanges lighting;
  RealismRanges realism;
};

// A configuration file that cannot be used. what() is "FILE:LINE: KEY: PROBLEM" (the line and the
// key left out when there is none, e.g. an unreadable file or a TOML syntax error).
class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string file, int line, std::string key, std::string problem);

  const std::string& file() const { return file_; }
  int line() const { return line_; }  // 1-based; 0: not about one line
  // Dotted, "robot.radius_mm" or "controller.avoid_front"; empty for syntax errors.
  const std::string& key() const { return key_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string file_;
  int line_;
  std::string key_;
  std::string problem_;
};

// The defaults with the keys of the TOML file at `path` applied. Throws ConfigError.
Config loadConfig(const std::string& path);
// For a command's optional `--config FILE`: the defaults when `path` is empty, else loadConfig.
Config loadConfigOrDefaults(const std::string& path);
// As loadConfig, from text; `source_name` stands for the file in errors.
Config parseConfig(std::string_view toml_text, const std::string& source_name);

// `config` as a complete, commented TOML file (every key, its unit and range); parseConfig of it
// gives `config` back exactly.
std::string toToml(const Config& config);
// toToml(Config{}): the text of config/speedy.toml.
std::string defaultConfigText();

// One "section.key = value" line per key in table order, numbers in their shortest exact form:
// what configHash() hashes. The file's layout, comments and omitted keys do not enter it.
std::string canonicalText(const Config& config);
// FNV-1a 64 of canonicalText(config), as 16 lower-case hex digits: the same on every run and
// machine for the same effective configuration. Adding a key to the table changes every hash.
std::string configHash(const Config& config);
// The 64-bit FNV-1a hash of `bytes`.
std::uint64_t fnv1a64(std::string_view bytes);

// The parameter structs as the subsystems take them, completed from the other sections.
world::SimConfig simConfig(const Config& config);
// The simulator of a trial in `map` with `realism`: simConfig(config), the draw's robot and sonar
// factors, and the map's fabric boxes (BoxObstacle::fabric) as the soft obstacles.
world::SimConfig simConfig(const Config& config, const world::LabMap& map,
                           const TrialRealism& realism);
// The [camera] sections as a camera model (parseConfig has checked that they make one).
robot::CameraModel cameraModel(const Config& config);
// The [detector] section with the camera of cameraModel() and the tape colours and sizes of `map`
// (controller::vision::useMapLandmarks), the tape colours' channels that [detector] sets
// (DetectorTapeColours) replacing the map's.
controller::vision::DetectorParams detectorParams(const Config& config, const world::LabMap& map);
// The detector `kind` names, with its section's settings ([detector] and the map's tapes, or
// [detector.seed]). Throws std::invalid_argument when the map's tape colours cannot be told from
// the [detector] floor colour (controller::vision::colourGates).
std::unique_ptr<controller::vision::Detector> makeDetector(const Config& config,
                                                           controller::vision::DetectorKind kind,
                                                           const world::LabMap& map);
hw::PioneerClientConfig pioneerClientConfig(const Config& config);
// The controller for `profile`: [robot], [controller.stall_recover], [controller.avoid_front], and
// for the improved and navigate profiles the [controller] settings (navigate: with map_navigation).
controller::ControllerConfig controllerConfig(const Config& config, controller::Profile profile);

}  // namespace speedy::engine
