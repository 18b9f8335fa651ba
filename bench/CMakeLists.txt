find_package(benchmark REQUIRED)
file(GLOB GEOROVER_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(georover_bench ${GEOROVER_BENCH_SOURCES})
target_link_libraries(georover_bench PRIVATE georover_crosscheck)  # bench_crosscheck.cpp
target_link_libraries(georover_bench PRIVATE georover_cli georover_analysis georover_nav georover_mission benchmark::benchmark benchmark::benchmark_main)
# The campaign benchmark runs the built CLI as a user does.
target_compile_definitions(georover_bench PRIVATE GEOROVER_CLI="$<TARGET_FILE:georover>")
add_dependencies(georover_bench georover)
