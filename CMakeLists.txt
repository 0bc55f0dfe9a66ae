cmake_minimum_required(VERSION 3.25)
project(tihdp VERSION 0.1.0 LANGUAGES CXX)

# TIHDP toolkit: one library per top-level folder, dependencies only downward:
#   model <- sim <- policy <- analysis <- reports <- apps (the `tihdp` program)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TIHDP_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(TIHDP_FUZZ "Build libFuzzer targets (requires clang)" OFF)
option(TIHDP_BENCHMARKS "Build Google Benchmark targets" ON)
option(TIHDP_TESTS "Build the test suite" ON)
# The simulator vectorizes across environments (8 float lanes); x86-64-v3 (AVX2+FMA) is the
# baseline of every machine this project runs on. FMA contraction is switched off below, so
# results are bitwise identical whatever the vector width the compiler picks.
set(TIHDP_ARCH "x86-64-v3" CACHE STRING "Value for -march (empty: compiler default)")
# Environments per simulator vector block: 8 (one AVX2 register) or 16 (one AVX-512 register).
# Both give the same bits per environment (tests/sim/lanes_test.cpp); 16 needs AVX-512F, so
# with the default architecture it builds for x86-64-v4 and the binaries then need a CPU with
# AVX-512 (they stop at start-up with a message on one without, see sim/cpu_check.cpp).
set(TIHDP_LANES 8 CACHE STRING "Float lanes per simulator vector block: 8 (AVX2) or 16 (AVX-512)")
set_property(CACHE TIHDP_LANES PROPERTY STRINGS 8 16)
if(NOT TIHDP_LANES MATCHES "^(8|16)$")
  message(FATAL_ERROR "TIHDP_LANES must be 8 or 16 (got '${TIHDP_LANES}')")
endif()
set(TIHDP_MARCH "${TIHDP_ARCH}")
if(TIHDP_LANES EQUAL 16 AND TIHDP_MARCH STREQUAL "x86-64-v3")
  set(TIHDP_MARCH "x86-64-v4")
  message(STATUS "TIHDP_LANES=16: building for x86-64-v4 (AVX-512) instead of x86-64-v3")
endif()

add_compile_options(-Wall -Wextra -Wpedantic)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 false positive on std::string concatenation at -O3 (GCC bug 105329).
  add_compile_options(-Wno-restrict)
endif()
# Determinism: never fuse a*b+c into an FMA behind our back (GCC does so by default when the
# target has FMA), and keep IEEE semantics (no -ffast-math). -fno-math-errno lets sqrt vectorize.
add_compile_options(-ffp-contract=off -fno-math-errno)
if(TIHDP_MARCH AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  add_compile_options(-march=${TIHDP_MARCH})
endif()
if(TIHDP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(TIHDP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "TIHDP_FUZZ needs clang (configure with -DCMAKE_CXX_COMPILER=clang++)")
  endif()
  # Instrument every project library for coverage; the fuzz targets add -fsanitize=fuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)

add_subdirectory(model)
add_subdirectory(sim)
add_subdirectory(policy)
add_subdirectory(analysis)
add_subdirectory(reports)
add_subdirectory(apps)

if(TIHDP_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
