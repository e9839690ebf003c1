# speedy_add_library(NAME <target> [FOLDER <subfolder>] [SOURCES <files>... | EXCLUDE <files>...]
#                    [DEPS <targets>...] [PRIVATE_DEPS <targets>...])
# One library per top-level folder: public headers in include/speedy/<folder>/, sources in src/.
# A folder holding more than one library keeps each in a subfolder named by FOLDER, laid out the
# same way (<subfolder>/include/speedy/<folder>/, <subfolder>/src/).
# SOURCES (file names in src/) builds only those; EXCLUDE every other one: one src/ split into two
# libraries that share its include folder (a model without the machinery that needs Box2D or
# OSMesa, for the robot-only build).
function(speedy_add_library)
  cmake_parse_arguments(ARG "" "NAME;FOLDER" "SOURCES;EXCLUDE;DEPS;PRIVATE_DEPS" ${ARGN})
  set(root ${CMAKE_CURRENT_SOURCE_DIR})
  if(ARG_FOLDER)
    set(root ${root}/${ARG_FOLDER})
  endif()
  if(ARG_SOURCES)
    list(TRANSFORM ARG_SOURCES PREPEND ${root}/src/ OUTPUT_VARIABLE sources)
  else()
    file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${root}/src/*.cpp)
    if(ARG_EXCLUDE)
      list(TRANSFORM ARG_EXCLUDE PREPEND ${root}/src/ OUTPUT_VARIABLE excluded)
      list(REMOVE_ITEM sources ${excluded})
    endif()
  endif()
  add_library(${ARG_NAME} ${sources})
  target_include_directories(${ARG_NAME} PUBLIC ${root}/include PRIVATE ${root}/src)
  target_link_libraries(${ARG_NAME} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
endfunction()

# speedy_add_test_folder(<folder> DEPS <targets>... [FILES <files>...] [SERIAL <gtest filter>]):
# every *.cpp in tests/<folder> (or only the FILES named, for the robot-only build) becomes one
# GoogleTest executable speedy_<folder>_tests, its tests registered with CTest under the label
# <folder> (`ctest -L engine`). A folder may be a subfolder (world/map: speedy_world_map_tests,
# label world/map, its data in tests/world/map/data). The tests the SERIAL filter selects
# ("Suite.*:Other.*") run RUN_SERIAL: they measure real time and must not share the machine with
# the other tests of a `ctest -j`.
function(speedy_add_test_folder folder)
  cmake_parse_arguments(ARG "" "SERIAL" "DEPS;FILES" ${ARGN})
  if(ARG_FILES)
    list(TRANSFORM ARG_FILES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/ OUTPUT_VARIABLE sources)
  else()
    file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  endif()
  if(NOT sources)
    return()
  endif()
  string(REPLACE "/" "_" target_stem ${folder})
  set(target speedy_${target_stem}_tests)
  add_executable(${target} ${sources})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main GTest::gmock)
  target_compile_definitions(${target} PRIVATE
    SPEEDY_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SPEEDY_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/${folder}/data"
    SPEEDY_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(ARG_SERIAL)
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 TEST_FILTER "-${ARG_SERIAL}"
                         PROPERTIES TIMEOUT 600 LABELS ${folder})
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 TEST_FILTER "${ARG_SERIAL}"
                         PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE LABELS ${folder})
  else()
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS ${folder})
  endif()
endfunction()
