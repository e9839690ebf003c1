# Tests mirror the source tree: tests/<folder>/*_test.cpp, test data in tests/<folder>/data/. Each
# folder's tests carry its label (speedy_add_test_folder); the scripts that run the `speedy` binary
# carry the label cli.
# The robot-only build (SPEEDY_WITH_SIM=OFF) has the folders and files that need no simulator or
# renderer: robot, world/map, controller, hw and the engine tests listed in engine_robot_tests.
speedy_add_test_folder(robot DEPS speedy_robot)
# The map tests build without Box2D; the simulator's tests drive it in the map tests' small labs.
speedy_add_test_folder(world/map DEPS speedy_map)
# `speedy map-check [--aria]` on good and bad maps, through the real binary.
add_test(NAME world.map_check_cli
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/world/map/map_check_cli_test.sh $<TARGET_FILE:speedy>
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(world.map_check_cli PROPERTIES LABELS cli)
# The controller runs on the robot: its vision tests read rendered frames from data/, never render.
speedy_add_test_folder(controller DEPS speedy_controller opencv_imgcodecs)
# The link tests run the protocol in real time (100 ms status cycles, 30-50 ms windows).
speedy_add_test_folder(hw DEPS speedy_hw
                       SERIAL "PtyLinkTest.*:PioneerTcpTest.*:PioneerConnectTest.*:PioneerServerTest.*")
# The engine tests of its robot part; with the simulator, the folder's every file.
set(engine_robot_tests backend_spec_test.cpp batch_stats_test.cpp camera_calibration_test.cpp
    config_test.cpp lab_plot_test.cpp robot_cli_test.cpp trial_log_test.cpp trial_loop_test.cpp
    view_server_test.cpp)
if(NOT SPEEDY_WITH_SIM)
  speedy_add_test_folder(engine FILES ${engine_robot_tests} DEPS speedy_engine speedy_view)
  add_dependencies(speedy_engine_tests speedy)
  # The robot-only build links neither Box2D nor OSMesa and refuses the simulated backend.
  add_test(NAME engine.robot_only_build
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/engine/robot_only_build_test.sh
                   $<TARGET_FILE:speedy> ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(engine.robot_only_build PROPERTIES LABELS cli)
  return()
endif()

speedy_add_test_folder(world/sim DEPS speedy_sim)
speedy_add_test_folder(render DEPS speedy_render opencv_imgcodecs nlohmann_json::nlohmann_json)
speedy_add_test_folder(engine DEPS speedy_engine_sim)

# A batch as a real Slurm job array on a single-node Slurm the test starts itself.
add_test(NAME engine.slurm_array_equals_single_run
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/engine/slurm_array_test.sh $<TARGET_FILE:speedy>
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(engine.slurm_array_equals_single_run
                     PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 LABELS cli)
# The engine tests run the real `speedy` binary: kill-and-resume in batch_test.cpp, every subcommand
# in cli_test.cpp (on a small input and on a bad one).
add_dependencies(speedy_engine_tests speedy)

# The whole system through the Pioneer protocol and the vision socket, against `speedy emulate`.
add_test(NAME engine.emulator_dock_end_to_end
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/engine/emulator_dock_test.sh $<TARGET_FILE:speedy>)
set_tests_properties(engine.emulator_dock_end_to_end
                     PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE LABELS cli)

# Every tracked C++ file is in the .clang-format style (a check of the sources, run by the full
# build's suite only).
add_test(NAME format.clang_format_check COMMAND ${PROJECT_SOURCE_DIR}/scripts/format.sh --check)

# `speedy report` in a real browser: Debian's chromium, headless, loads the report of a small
# batch; its numbers must be summary.json's, its gallery one card per failed trial, and it must log
# no console message. Skipped (77) only when chromium is not installed.
add_executable(report_in_browser_test browser/report_in_browser_test.cpp)
target_include_directories(report_in_browser_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(report_in_browser_test PRIVATE nlohmann_json::nlohmann_json fmt::fmt
                      opencv_imgcodecs)
add_dependencies(report_in_browser_test speedy)
add_test(NAME engine.report_in_browser
         COMMAND report_in_browser_test $<TARGET_FILE:speedy> ${PROJECT_SOURCE_DIR})
set_tests_properties(engine.report_in_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS cli)

# `speedy view` in a real browser: chromium headless, driven over the DevTools protocol on a pipe,
# against a live simulated trial: no console message, >= 5 state updates per second, changing camera
# images, the robot drawn at its true pose (a pixel probe), pause holds the simulated clock and
# step advances it one cycle. Skipped (77) only when chromium is not installed.
add_executable(view_in_browser_test browser/view_in_browser_test.cpp)
target_include_directories(view_in_browser_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(view_in_browser_test PRIVATE nlohmann_json::nlohmann_json fmt::fmt
                      opencv_imgcodecs)
add_dependencies(view_in_browser_test speedy)
add_test(NAME engine.view_in_browser
         COMMAND view_in_browser_test $<TARGET_FILE:speedy> ${PROJECT_SOURCE_DIR})
set_tests_properties(engine.view_in_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS cli)

# The navigate profile's particles and planned path in chromium, by pixel probes: live (spread at
# the first cycle, then along the path it follows) and in a replay of a navigate --out folder.
# Skipped (77) only when chromium is not installed.
add_executable(navigate_in_browser_test browser/navigate_in_browser_test.cpp)
target_include_directories(navigate_in_browser_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(navigate_in_browser_test PRIVATE nlohmann_json::nlohmann_json fmt::fmt
                      opencv_imgcodecs)
add_dependencies(navigate_in_browser_test speedy)
add_test(NAME engine.navigate_in_browser
         COMMAND navigate_in_browser_test $<TARGET_FILE:speedy> ${PROJECT_SOURCE_DIR})
set_tests_properties(engine.navigate_in_browser
                     PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS cli)

# The screenshot tool of scripts/docs-screenshots.sh (no test of its own).
add_executable(page_screenshot browser/page_screenshot.cpp)
target_include_directories(page_screenshot PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(page_screenshot PRIVATE nlohmann_json::nlohmann_json fmt::fmt opencv_imgcodecs)
