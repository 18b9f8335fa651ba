# libFuzzer targets. Needs clang; wire it from the top level with, e.g.:
#   option(GEOROVER_FUZZ "Build the libFuzzer targets (clang only)" OFF)
#   if(GEOROVER_FUZZ)
#     add_subdirectory(fuzz)
#   endif()
# then: cmake -B build/fuzz -DCMAKE_CXX_COMPILER=clang++ -DGEOROVER_FUZZ=ON && cmake --build build/fuzz
#       --target fuzz_protocol && build/fuzz/fuzz/fuzz_protocol -max_total_time=60
# scripts/run-fuzz does the same without CMake (and seeds the corpus).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "fuzz/: libFuzzer needs clang (CMAKE_CXX_COMPILER=clang++); fuzz targets skipped")
  return()
endif()
file(GLOB GEOROVER_FUZZ_CORE_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/core/*.cpp)
set(GEOROVER_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
add_executable(fuzz_protocol fuzz_protocol.cpp ${GEOROVER_FUZZ_CORE_SOURCES})
target_include_directories(fuzz_protocol PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(fuzz_protocol PRIVATE ${GEOROVER_FUZZ_FLAGS})
target_link_options(fuzz_protocol PRIVATE ${GEOROVER_FUZZ_FLAGS})
add_executable(fuzz_make_seeds make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE georover_core)
