# The libFuzzer targets, a project of its own built with clang++ by scripts/run-fuzz (the main build
# uses g++ and no -fsanitize=fuzzer):
#   fuzz_protocol  the serial-protocol decoders and the controller (core/)
#   fuzz_scenario  the scenario loader: TOML text → parse → key registry → validation (sim/)
#   make_seeds     writes the protocol fuzzer's seed corpus (one valid frame of every type)
cmake_minimum_required(VERSION 3.25)
project(georover_fuzz LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
get_filename_component(ROOT "${CMAKE_CURRENT_SOURCE_DIR}/.." ABSOLUTE)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_path(TOMLPP_INCLUDE toml++/toml.h REQUIRED)

set(SANITIZE -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
add_compile_options(-O1 -g -Wall -Wextra -Wpedantic)

file(GLOB CORE_SOURCES CONFIGURE_DEPENDS ${ROOT}/core/*.cpp)
# What the scenario loader needs: the loader and registry, and the models whose constructors and
# validate() it calls (the runner is not part of a load).
set(SIM_SOURCES vehicle/battery vehicle/bridge_driver vehicle/drivetrain world/fields vehicle/friction world/geometry
    world/ground world/pgm scenario/scenario scenario/scenario_keys scenario/scenario_schema sensors/sensor_common
    sensors/sensor_encoder sensors/sensor_gas sensors/sensor_geiger sensors/sensor_imu sensors/sensor_range
    sensors/sensor_temperature sensors/sensor_vibration run/speed_loop sensors/range_cone world/terrain vehicle/turn
    vehicle/vehicle)
list(TRANSFORM SIM_SOURCES PREPEND ${ROOT}/sim/)
list(TRANSFORM SIM_SOURCES APPEND .cpp)
list(APPEND SIM_SOURCES ${ROOT}/nav/stability.cpp)  # the tip-over model sim shares with nav/
list(APPEND SIM_SOURCES ${ROOT}/mission/executive.cpp)  # [mission] keys are checked by the executive's check()
set(EMBEDDED ${CMAKE_CURRENT_BINARY_DIR}/embedded_scenarios.cpp)
file(GLOB SCENARIOS CONFIGURE_DEPENDS ${ROOT}/scenarios/*.toml)
add_custom_command(OUTPUT ${EMBEDDED}
  COMMAND ${CMAKE_COMMAND} -DOUT=${EMBEDDED} -DDIR=${ROOT}/scenarios -P ${ROOT}/cmake/embed_scenarios.cmake
  DEPENDS ${SCENARIOS} ${ROOT}/cmake/embed_scenarios.cmake)

# Instrumented for coverage and sanitizers (the fuzzers link these).
add_library(fuzz_core STATIC ${CORE_SOURCES})
target_include_directories(fuzz_core PUBLIC ${ROOT})
target_compile_options(fuzz_core PUBLIC -fsanitize=fuzzer-no-link ${SANITIZE})
target_link_options(fuzz_core PUBLIC ${SANITIZE})

add_library(fuzz_sim STATIC ${SIM_SOURCES} ${EMBEDDED})
# toml++ compiled into the fuzzer (header-only), so its parser is instrumented too; its assertions as
# in the shipped library (fuzz/toml_config.h says why).
target_compile_options(fuzz_sim PUBLIC -include ${ROOT}/fuzz/toml_config.h
                       -fsanitize-ignorelist=${ROOT}/fuzz/ubsan_ignore.txt)
target_include_directories(fuzz_sim PUBLIC ${TOMLPP_INCLUDE})
target_link_libraries(fuzz_sim PUBLIC fuzz_core Eigen3::Eigen)

add_executable(fuzz_protocol ${ROOT}/fuzz/fuzz_protocol.cpp ${ROOT}/companion/robot_link.cpp)
target_link_libraries(fuzz_protocol PRIVATE fuzz_core)
target_link_options(fuzz_protocol PRIVATE -fsanitize=fuzzer)

add_executable(fuzz_scenario ${ROOT}/fuzz/fuzz_scenario.cpp)
target_link_libraries(fuzz_scenario PRIVATE fuzz_sim)
target_link_options(fuzz_scenario PRIVATE -fsanitize=fuzzer)

# The seed writer is an ordinary program (no fuzzer main, no sanitizers).
add_executable(make_seeds ${ROOT}/fuzz/make_seeds.cpp ${CORE_SOURCES})
target_include_directories(make_seeds PRIVATE ${ROOT})
