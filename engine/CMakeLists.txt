# Two libraries, one include path (speedy/engine/*.hpp, namespace speedy::engine):
# - speedy_engine (src/, include/): a trial wherever it runs: the trial loop and the backend
#   factory, the hardware backend (a Pioneer over serial or TCP, the real camera or the vision
#   server), the backend flags, the configuration file, the realism plans and draws, trial records
#   and logs, output folders, plots and the calibrations (from camera frames). No Box2D, no
#   OSMesa: it links only the simulator's and renderer's parameters (speedy_sim_params,
#   speedy_render_params).
# - speedy_engine_sim (sim/): the in-process simulated trial (the Box2D robot, the OSMesa camera),
#   batches and their worker pool, the emulator's robot and camera. Not built without
#   SPEEDY_WITH_SIM; it registers the simulated backend with the factory through `speedy`
#   (cli/simulated_backend.cpp), so speedy_engine never links it.
speedy_add_library(NAME speedy_engine
  DEPS speedy_robot speedy_map speedy_sim_params speedy_render_params speedy_controller speedy_hw
       nlohmann_json::nlohmann_json fmt::fmt opencv_imgcodecs opencv_calib3d opencv_videoio
  PRIVATE_DEPS Threads::Threads tomlplusplus::tomlplusplus)
# - speedy_view (view/): the live viewer's HTTP server (cpp-httplib) and its page, compiled in from
#   view/page/viewer.html; the scene and cycle events it serves, replays. Needs no simulator, so the
#   robot-only build has it too; the simulated trial's controls are speedy_engine_sim's.
configure_file(view/page/viewer.html ${CMAKE_CURRENT_BINARY_DIR}/view/viewer.html COPYONLY)
file(READ ${CMAKE_CURRENT_BINARY_DIR}/view/viewer.html SPEEDY_VIEW_PAGE)
configure_file(view/page/view_page.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/view/view_page.cpp @ONLY)
speedy_add_library(NAME speedy_view FOLDER view
  DEPS speedy_engine nlohmann_json::nlohmann_json opencv_core
  PRIVATE_DEPS PkgConfig::HTTPLIB Threads::Threads opencv_imgcodecs opencv_videoio)
target_sources(speedy_view PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/view/view_page.cpp)
if(SPEEDY_WITH_SIM)
  speedy_add_library(NAME speedy_engine_sim FOLDER sim
    DEPS speedy_engine speedy_view speedy_sim speedy_render
    PRIVATE_DEPS Threads::Threads)
  # The program's version, part of every batch's identity.
  target_compile_definitions(speedy_engine_sim PRIVATE SPEEDY_VERSION="${PROJECT_VERSION}")
endif()

# The command line: each listed engine/cli/*.cpp registers its own subcommands (see
# command_registry.hpp). The robot's commands need no simulator; the others are built with it.
set(cli_robot_sources main.cpp cli_util.cpp config_command.cpp map_check_command.cpp
    dock_command.cpp vision_server_command.cpp vision_eval_command.cpp calibrate_command.cpp)
set(cli_sim_sources simulated_backend.cpp batch_command.cpp dataset_command.cpp drive_command.cpp
    emulate_command.cpp render_command.cpp bench_physics_command.cpp bench_render_command.cpp
    bench_trial_command.cpp bench_vision_command.cpp report_command.cpp view_command.cpp)
set(cli_sources ${cli_robot_sources})
set(cli_libraries speedy_engine speedy_view)
if(SPEEDY_WITH_SIM)
  list(APPEND cli_sources ${cli_sim_sources})
  set(cli_libraries speedy_engine_sim)
endif()
list(TRANSFORM cli_sources PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/cli/)
add_executable(speedy ${cli_sources})
target_link_libraries(speedy PRIVATE ${cli_libraries} CLI11::CLI11 spdlog::spdlog)
# `build/speedy`, where the README's commands expect it.
set_target_properties(speedy PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_compile_definitions(speedy PRIVATE SPEEDY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
