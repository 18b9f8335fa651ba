cmake_minimum_required(VERSION 3.25)
project(georover VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(GEOROVER_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GEOROVER_TESTS "Build the test suites" ON)
option(GEOROVER_BENCH "Build the benchmarks" ON)

# ccache (Debian's, installed by scripts/install-deps) when present: a rebuild of unchanged sources, in this tree
# or in another clone of it (paths under the source folder are hashed relative to it), is a cache hit.
option(GEOROVER_CCACHE "Compile through ccache when it is installed" ON)
find_program(GEOROVER_CCACHE_PROGRAM ccache)
if(GEOROVER_CCACHE AND GEOROVER_CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${PROJECT_SOURCE_DIR} CCACHE_NOHASHDIR=1
      ${GEOROVER_CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CMAKE_CXX_COMPILER_LAUNCHER})
endif()

add_compile_options(-Wall -Wextra -Wpedantic)
if(GEOROVER_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(SQLite3 REQUIRED)

# --- core: portable robot brain (also compiled for atmega328p, see tests) -------------------
file(GLOB GEOROVER_CORE_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/core/*.cpp)
add_library(georover_core STATIC ${GEOROVER_CORE_SOURCES})
target_include_directories(georover_core PUBLIC ${PROJECT_SOURCE_DIR})

# --- companion: the robot link (bytes <-> RobotState / RobotCommand in SI units) and the Companion interface.
# Host only; it may include core/ (the protocol and kinematics), never sim/ or hil/ (ctest companion_layer_includes).
file(GLOB GEOROVER_COMPANION_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/companion/*.cpp)
add_library(georover_companion STATIC ${GEOROVER_COMPANION_SOURCES})
target_link_libraries(georover_companion PUBLIC georover_core)

# --- nav: companion-side navigation (occupancy, traversability, costmap, planner, odometry EKF, calibration,
# scan matcher, follower, safety; host only). Part of the companion layer: includes only core/, companion/ and
# nav/ (ctest nav_layer_includes). The tip-over model (nav/stability.h) is shared with sim.
file(GLOB GEOROVER_NAV_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/nav/*.cpp)
add_library(georover_nav STATIC ${GEOROVER_NAV_SOURCES})
target_link_libraries(georover_nav PUBLIC georover_core georover_companion Eigen3::Eigen tomlplusplus::tomlplusplus)

# --- survey: companion-side measurement (gas curves and lag compensation, dose rate with Poisson intervals,
# kernel mean/variance hazard layers, radiation source fit; host only). Part of the companion layer: includes only
# core/, companion/, nav/ and survey/ (ctest survey_layer_includes).
file(GLOB GEOROVER_SURVEY_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/survey/*.cpp)
add_library(georover_survey STATIC ${GEOROVER_SURVEY_SOURCES})
target_link_libraries(georover_survey PUBLIC georover_nav Eigen3::Eigen)

# --- mission: the mission executive (companion layer; includes only core/, companion/, nav/, survey/, mission/;
# ctest mission_layer_includes).
file(GLOB GEOROVER_MISSION_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/mission/*.cpp)
add_library(georover_mission STATIC ${GEOROVER_MISSION_SOURCES})
target_link_libraries(georover_mission PUBLIC georover_survey georover_nav)

# --- sim: host physics, terrain, fields, sensors, scenarios (double precision, host only) ---------
file(GLOB GEOROVER_SIM_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/sim/*/*.cpp)
# The shipped scenarios are compiled in, so `georover sim mine_gallery` works from any folder.
file(GLOB GEOROVER_SCENARIOS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/*.toml)
set(GEOROVER_EMBEDDED_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_scenarios.cpp)
add_custom_command(
  OUTPUT ${GEOROVER_EMBEDDED_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${GEOROVER_EMBEDDED_CPP} -DDIR=${PROJECT_SOURCE_DIR}/scenarios
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_scenarios.cmake
  DEPENDS ${GEOROVER_SCENARIOS} ${PROJECT_SOURCE_DIR}/cmake/embed_scenarios.cmake
  COMMENT "Embedding scenarios/*.toml")
add_library(georover_sim STATIC ${GEOROVER_SIM_SOURCES} ${GEOROVER_EMBEDDED_CPP})
target_link_libraries(georover_sim PUBLIC georover_core georover_companion georover_nav georover_mission Eigen3::Eigen tomlplusplus::tomlplusplus SQLite::SQLite3)

# --- crosscheck: the MuJoCo model of the robot and the planar-vs-MuJoCo experiments (host only; beside sim, never
# included by the companion layers). Debian's libmujoco-dev 2.2.2 (its CMake package needs libqhull-dev).
find_package(mujoco REQUIRED)
file(GLOB GEOROVER_CROSSCHECK_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/crosscheck/*.cpp)
add_library(georover_crosscheck STATIC ${GEOROVER_CROSSCHECK_SOURCES})
target_link_libraries(georover_crosscheck PUBLIC georover_sim mujoco::mujoco)

# --- telemetry: logs, CSV, SVG plots, reports -------------------------------------------------
file(GLOB GEOROVER_TELEMETRY_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/telemetry/*.cpp)
# The HTML reports inline Debian's dygraphs and Leaflet (no CDN): embedded at build time.
set(GEOROVER_WEB_ASSETS_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/web_assets.cpp)
set(GEOROVER_DYGRAPHS_DIR /usr/share/javascript/dygraphs CACHE PATH "libjs-dygraphs")
set(GEOROVER_LEAFLET_DIR /usr/share/javascript/leaflet CACHE PATH "libjs-leaflet")
add_custom_command(
  OUTPUT ${GEOROVER_WEB_ASSETS_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${GEOROVER_WEB_ASSETS_CPP} -DDYGRAPHS_DIR=${GEOROVER_DYGRAPHS_DIR}
          -DLEAFLET_DIR=${GEOROVER_LEAFLET_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/embed_web_assets.cmake
  DEPENDS ${PROJECT_SOURCE_DIR}/cmake/embed_web_assets.cmake ${GEOROVER_DYGRAPHS_DIR}/dygraph.min.js
          ${GEOROVER_LEAFLET_DIR}/leaflet.js
  COMMENT "Embedding dygraphs and Leaflet for the HTML reports")
add_library(georover_telemetry STATIC ${GEOROVER_TELEMETRY_SOURCES} ${GEOROVER_WEB_ASSETS_CPP})
target_link_libraries(georover_telemetry PUBLIC georover_core SQLite::SQLite3 nlohmann_json::nlohmann_json)

# --- station: the ground station's live dashboard (HTTP + Server-Sent Events with Debian's cpp-httplib; its page
# inlines the telemetry layer's embedded dygraphs and Leaflet). Host only; includes no sim/, hil/ or apps/.
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
file(GLOB GEOROVER_STATION_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/station/*.cpp)
add_library(georover_station STATIC ${GEOROVER_STATION_SOURCES})
target_link_libraries(georover_station PUBLIC georover_telemetry nlohmann_json::nlohmann_json PkgConfig::HTTPLIB Threads::Threads)

# --- analysis: host-only studies (paper reproduction, gain tuning) ---------------------------
file(GLOB GEOROVER_ANALYSIS_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/analysis/*.cpp)
add_library(georover_analysis STATIC ${GEOROVER_ANALYSIS_SOURCES})
target_link_libraries(georover_analysis PUBLIC georover_core georover_sim georover_telemetry)

# --- firmware: the Arduino Uno build (avr-g++), a separate CMake project with its own toolchain --------
# Built as part of `all` so that every `make test` compiles what a user flashes and checks its size.
if(EXISTS ${PROJECT_SOURCE_DIR}/firmware/CMakeLists.txt)
  include(ExternalProject)
  set(GEOROVER_FIRMWARE_DIR ${CMAKE_BINARY_DIR}/firmware)
  set(GEOROVER_FIRMWARE_ELF ${GEOROVER_FIRMWARE_DIR}/georover.elf)
  ExternalProject_Add(firmware
    SOURCE_DIR ${PROJECT_SOURCE_DIR}/firmware
    BINARY_DIR ${GEOROVER_FIRMWARE_DIR}
    CMAKE_ARGS -DCMAKE_TOOLCHAIN_FILE=${PROJECT_SOURCE_DIR}/cmake/avr-toolchain.cmake -DCMAKE_BUILD_TYPE=MinSizeRel
               -DGEOROVER_ROOT=${PROJECT_SOURCE_DIR}
    BUILD_ALWAYS ON
    INSTALL_COMMAND ""
    BUILD_BYPRODUCTS ${GEOROVER_FIRMWARE_ELF})
endif()

# --- the sensor board's firmware (an Arduino Nano: core::SensorBoard + its parts' drivers), same toolchain --
if(EXISTS ${PROJECT_SOURCE_DIR}/firmware/sensor_board/CMakeLists.txt)
  include(ExternalProject)
  set(GEOROVER_SENSOR_BOARD_DIR ${CMAKE_BINARY_DIR}/firmware-sensor-board)
  set(GEOROVER_SENSOR_BOARD_ELF ${GEOROVER_SENSOR_BOARD_DIR}/sensor_board.elf)
  ExternalProject_Add(sensor_board_firmware
    SOURCE_DIR ${PROJECT_SOURCE_DIR}/firmware/sensor_board
    BINARY_DIR ${GEOROVER_SENSOR_BOARD_DIR}
    CMAKE_ARGS -DCMAKE_TOOLCHAIN_FILE=${PROJECT_SOURCE_DIR}/cmake/avr-toolchain.cmake -DCMAKE_BUILD_TYPE=MinSizeRel
               -DGEOROVER_ROOT=${PROJECT_SOURCE_DIR}
    BUILD_ALWAYS ON
    INSTALL_COMMAND ""
    BUILD_BYPRODUCTS ${GEOROVER_SENSOR_BOARD_ELF})
endif()

# --- hil: hardware-in-the-loop bridge (libsimavr) ------------------------------------------------
find_package(PkgConfig REQUIRED)
pkg_check_modules(SIMAVR REQUIRED IMPORTED_TARGET simavr)
file(GLOB GEOROVER_HIL_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/hil/*.cpp)
if(GEOROVER_HIL_SOURCES)
  add_library(georover_hil STATIC ${GEOROVER_HIL_SOURCES})
  target_link_libraries(georover_hil PUBLIC georover_sim PkgConfig::SIMAVR elf)
  target_include_directories(georover_hil PUBLIC ${SIMAVR_INCLUDE_DIRS})
  if(DEFINED GEOROVER_FIRMWARE_ELF)
    target_compile_definitions(georover_hil PUBLIC GEOROVER_DEFAULT_FIRMWARE="${GEOROVER_FIRMWARE_ELF}")
  endif()
endif()

# --- the georover CLI ------------------------------------------------------------------------
# Everything but main() is a library, so that the tests can build the real CLI11 app and walk its options.
# `georover --version` names the git revision: written at every build, recompiled only when it changes.
set(GEOROVER_VERSION_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/version_info.cpp)
add_custom_target(georover_version_info
  COMMAND ${CMAKE_COMMAND} -DOUT=${GEOROVER_VERSION_CPP} -DSRC=${PROJECT_SOURCE_DIR} -DVERSION=${PROJECT_VERSION}
          -P ${PROJECT_SOURCE_DIR}/cmake/git_version.cmake
  BYPRODUCTS ${GEOROVER_VERSION_CPP}
  COMMENT "Git revision for georover --version")
file(GLOB GEOROVER_APP_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/apps/georover/*.cpp)
list(REMOVE_ITEM GEOROVER_APP_SOURCES ${PROJECT_SOURCE_DIR}/apps/georover/main.cpp)
add_library(georover_cli STATIC ${GEOROVER_APP_SOURCES} ${GEOROVER_VERSION_CPP})
add_dependencies(georover_cli georover_version_info)
target_link_libraries(georover_cli PUBLIC georover_analysis georover_nav georover_station CLI11::CLI11 nlohmann_json::nlohmann_json)
# `georover campaign --mpi` shards a campaign over OpenMPI ranks (Debian's openmpi-bin, libopenmpi-dev); only
# apps/georover/campaign_mpi.cpp includes <mpi.h>, and MPI is initialised only under --mpi.
find_package(MPI REQUIRED COMPONENTS C)
target_link_libraries(georover_cli PRIVATE MPI::MPI_C)
# The C API from C++ (OpenMPI's deprecated C++ bindings are not wanted and not linked).
set_source_files_properties(${PROJECT_SOURCE_DIR}/apps/georover/campaign_mpi.cpp PROPERTIES
                            COMPILE_DEFINITIONS "OMPI_SKIP_MPICXX=1;MPICH_SKIP_MPICXX=1")
if(TARGET georover_hil)
  target_link_libraries(georover_cli PUBLIC georover_hil)
  target_compile_definitions(georover_cli PUBLIC GEOROVER_HAVE_HIL=1)
endif()
# `georover crosscheck` (the MuJoCo cross-check of the vehicle model).
target_link_libraries(georover_cli PUBLIC georover_crosscheck)
target_compile_definitions(georover_cli PUBLIC GEOROVER_HAVE_MUJOCO=1)
if(DEFINED GEOROVER_FIRMWARE_DIR)
  target_compile_definitions(georover_cli PUBLIC GEOROVER_DEFAULT_HEX="${GEOROVER_FIRMWARE_DIR}/georover.hex")
endif()
add_executable(georover ${PROJECT_SOURCE_DIR}/apps/georover/main.cpp)
target_link_libraries(georover PRIVATE georover_cli)
if(TARGET firmware)
  add_dependencies(georover firmware)
endif()

if(GEOROVER_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GEOROVER_BENCH)
  add_subdirectory(bench)
endif()
