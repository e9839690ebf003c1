# Tests mirror the source tree: tests/<folder>/*_test.cpp, test data in tests/<folder>/data/.
speedy_add_test_folder(robot DEPS speedy_robot)
# The map tests build without Box2D; the simulator's tests drive it in the map tests' small labs.
speedy_add_test_folder(world/map DEPS speedy_map)
speedy_add_test_folder(world/sim DEPS speedy_sim)
# `speedy map-check [--aria]` on good and bad maps, through the real binary.
add_test(NAME world.map_check_cli
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/world/map/map_check_cli_test.sh $<TARGET_FILE:speedy>
                 ${PROJECT_SOURCE_DIR})
speedy_add_test_folder(render DEPS speedy_render opencv_imgcodecs nlohmann_json::nlohmann_json)
speedy_add_test_folder(controller DEPS speedy_controller opencv_imgcodecs)
# The link tests run the protocol in real time (100 ms status cycles, 30-50 ms windows).
speedy_add_test_folder(hw DEPS speedy_hw
                       SERIAL "PtyLinkTest.*:PioneerTcpTest.*:PioneerConnectTest.*:PioneerServerTest.*")
speedy_add_test_folder(engine DEPS speedy_engine)

# A batch as a real Slurm job array on a single-node Slurm the test starts itself.
add_test(NAME engine.slurm_array_equals_single_run
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/engine/slurm_array_test.sh $<TARGET_FILE:speedy>
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(engine.slurm_array_equals_single_run PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
# The engine tests run the real `speedy` binary: kill-and-resume in batch_test.cpp, every subcommand
# in cli_test.cpp (on a small input and on a bad one).
if(TARGET speedy_engine_tests)
  add_dependencies(speedy_engine_tests speedy)
endif()

# The whole system through the Pioneer protocol and the vision socket, against `speedy emulate`.
add_test(NAME engine.emulator_dock_end_to_end
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/engine/emulator_dock_test.sh $<TARGET_FILE:speedy>)
set_tests_properties(engine.emulator_dock_end_to_end PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)

# Every tracked C++ file is in the .clang-format style.
add_test(NAME format.clang_format_check COMMAND ${PROJECT_SOURCE_DIR}/scripts/format.sh --check)

# `speedy report` in a real browser: Debian's chromium, headless, loads the report of a small
# batch; its numbers must be summary.json's, its gallery one card per failed trial, and it must log
# no console message. Skipped (77) only when chromium is not installed.
add_executable(report_in_browser_test browser/report_in_browser_test.cpp)
target_link_libraries(report_in_browser_test PRIVATE nlohmann_json::nlohmann_json fmt::fmt)
add_dependencies(report_in_browser_test speedy)
add_test(NAME engine.report_in_browser
         COMMAND report_in_browser_test $<TARGET_FILE:speedy> ${PROJECT_SOURCE_DIR})
set_tests_properties(engine.report_in_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
