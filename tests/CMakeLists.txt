find_package(GTest REQUIRED)
find_package(rapidcheck REQUIRED)
include(GoogleTest)

# One test binary per layer; one test source file per source file of that layer (tests/<layer>/test_<name>.cpp).
function(georover_layer_tests layer)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(test_${layer} ${sources})
  target_link_libraries(test_${layer} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main GTest::gmock rapidcheck)
  target_compile_definitions(test_${layer} PRIVATE GEOROVER_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                   GEOROVER_CLI="$<TARGET_FILE:georover>")
  # Property tests draw from a fixed rapidcheck seed, so every run tests the same cases.
  gtest_discover_tests(test_${layer} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${layer}
                       ENVIRONMENT "RC_PARAMS=seed=20261212")
endfunction()

georover_layer_tests(core georover_core)
georover_layer_tests(companion georover_companion)
georover_layer_tests(nav georover_nav)
georover_layer_tests(survey georover_survey)
georover_layer_tests(mission georover_mission)
georover_layer_tests(sim georover_sim)
georover_layer_tests(telemetry georover_telemetry)
georover_layer_tests(station georover_station)
georover_layer_tests(analysis georover_analysis)
georover_layer_tests(nav_est georover_nav georover_sim)
georover_layer_tests(survey_sim georover_survey georover_sim)
if(TARGET georover_hil)
  georover_layer_tests(hil georover_hil)
endif()
georover_layer_tests(crosscheck georover_crosscheck nlohmann_json::nlohmann_json)
if(TARGET test_crosscheck)
  add_dependencies(test_crosscheck georover)  # its CLI tests run the built binary
endif()
georover_layer_tests(apps georover_cli)
if(TARGET test_apps)
  add_dependencies(test_apps georover)
endif()

# core/ must compile unchanged for the ATmega328P with avr-g++ (gnu++14, no heap/exceptions/RTTI/STL).
add_test(NAME core_compiles_for_atmega328p COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-core-avr
         ${CMAKE_CURRENT_BINARY_DIR}/avr-core)
set_tests_properties(core_compiles_for_atmega328p PROPERTIES LABELS avr)

# The companion layer sees the robot only through the wire contract: nothing under companion/ may include
# sim/, hil/ (or firmware/, telemetry/, analysis/, apps/, core/controller.h). The self-test proves the check
# fails on an offending include.
add_test(NAME companion_layer_includes COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-companion-includes
         ${PROJECT_SOURCE_DIR}/companion)
add_test(NAME companion_layer_includes_rejects_sim
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-companion-includes --self-test
         ${CMAKE_CURRENT_BINARY_DIR}/companion-includes-selftest)
add_test(NAME nav_layer_includes COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-companion-includes
         ${PROJECT_SOURCE_DIR}/nav)
add_test(NAME survey_layer_includes COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-companion-includes
         ${PROJECT_SOURCE_DIR}/survey)
add_test(NAME mission_layer_includes COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-companion-includes
         ${PROJECT_SOURCE_DIR}/mission)
set_tests_properties(companion_layer_includes companion_layer_includes_rejects_sim nav_layer_includes survey_layer_includes
                     mission_layer_includes
                     PROPERTIES LABELS layers)

# The Uno firmware (top-level ExternalProject `firmware`): what a user flashes must fit the Uno, and the
# Arduino IDE export of it must build the same way.
if(DEFINED GEOROVER_FIRMWARE_ELF)
  add_test(NAME firmware_fits_uno COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-firmware-size ${GEOROVER_FIRMWARE_ELF})
  add_test(NAME firmware_size_check_rejects_oversized
           COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-firmware-size --self-test ${CMAKE_CURRENT_BINARY_DIR}/firmware-size-selftest)
  add_test(NAME firmware_arduino_export_builds
           COMMAND ${PROJECT_SOURCE_DIR}/scripts/export-arduino-sketch ${CMAKE_CURRENT_BINARY_DIR}/arduino-export --check)
  set_tests_properties(firmware_fits_uno firmware_size_check_rejects_oversized firmware_arduino_export_builds
                       PROPERTIES LABELS "avr;firmware" TIMEOUT 300)
endif()

# The sensor board's firmware (top-level ExternalProject `sensor_board_firmware`) must fit an Arduino Nano.
if(DEFINED GEOROVER_SENSOR_BOARD_ELF)
  add_test(NAME sensor_board_firmware_fits_nano
           COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-sensor-board-size ${GEOROVER_SENSOR_BOARD_ELF})
  set_tests_properties(sensor_board_firmware_fits_nano PROPERTIES LABELS "avr;firmware")
endif()

# The live dashboard in a real browser: headless chromium through chromedriver and selenium (issue 12 §2).
# Wall-clock paced (`mission --real-time`): about 40 s. Debian's own python3 (python3-selenium is installed for it).
add_test(NAME browser_dashboard COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/browser/dashboard_test.py $<TARGET_FILE:georover>
         ${CMAKE_CURRENT_BINARY_DIR}/dashboard.png)
set_tests_properties(browser_dashboard PROPERTIES LABELS browser TIMEOUT 180)
# A campaign's summary.html drawn by the same browser (issue 13 §1): about 5 s.
add_test(NAME browser_campaign_summary COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/browser/campaign_summary_test.py $<TARGET_FILE:georover>)
set_tests_properties(browser_campaign_summary PROPERTIES LABELS browser TIMEOUT 120)
