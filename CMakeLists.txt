cmake_minimum_required(VERSION 3.25)
project(speedy VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(SPEEDY_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SPEEDY_BUILD_TESTS "Build the GoogleTest suite" ON)
# The libFuzzer targets of fuzz/ (fuzz/build.sh): the tree built with clang, every library
# instrumented for the fuzzer with ASan and UBSan.
option(SPEEDY_FUZZ "Build only the libFuzzer targets (needs clang)" OFF)
# OFF: the robot-only build, for the laptop on the robot: `speedy dock --robot serial:...|tcp:...`,
# `speedy vision-server` and the other commands that need no simulator (config, map-check,
# calibrate, vision-eval), and their tests. Box2D and OSMesa are not looked for and nothing links
# them: no simulator, renderer, batch, dataset, emulator or bench.
option(SPEEDY_WITH_SIM "Build the simulator and the renderer (Box2D, OSMesa) and their commands" ON)

# -ffp-contract=off: no fused multiply-adds, so a trajectory does not depend on the compiler's choice
# or the target's FMA unit.
add_compile_options(-Wall -Wextra -ffp-contract=off)
if(SPEEDY_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SPEEDY_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  set(SPEEDY_BUILD_TESTS OFF)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SPEEDY_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

include(cmake/SpeedyLibrary.cmake)

find_package(PkgConfig REQUIRED)
if(SPEEDY_WITH_SIM)
  find_package(box2d 2.4 REQUIRED)
  pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
endif()
# The live viewer's HTTP server (engine/view): Debian's libcpp-httplib-dev, a compiled library.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio calib3d)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(tomlplusplus 3 REQUIRED)
find_package(Threads REQUIRED)

# Dependency direction: controller -> robot, world -> robot, render -> world, hw -> robot,
# engine -> everything. Each folder is one library, or two where a part needs Box2D or OSMesa
# (world, render, engine: the part without is all the robot-only build has).
add_subdirectory(robot)
add_subdirectory(world)
add_subdirectory(render)
add_subdirectory(controller)
add_subdirectory(hw)
add_subdirectory(engine)
add_subdirectory(fuzz)

if(SPEEDY_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
