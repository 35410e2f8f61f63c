cmake_minimum_required(VERSION 3.20)
project(Meniscus VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MENISCUS_NATIVE "Optimise for this machine's CPU (-march=native)" ON)
option(MENISCUS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MENISCUS_BUILD_TESTS "Build the test suite" ON)
option(MENISCUS_BUILD_BENCH "Build the Google Benchmark harness" ON)
option(MENISCUS_FUZZ "Build the libFuzzer target tests/fuzz (clang only; instruments everything with ASan + UBSan)" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.9 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenMP REQUIRED)

add_compile_options(-Wall -Wextra -Wno-unknown-pragmas)
# Nothing reads errno after a math call: without it sqrt is one instruction (and vectorises)
# instead of a test and a possible library call per pair. Results are unchanged (IEEE sqrt).
add_compile_options(-fno-math-errno)
# Nothing reads the floating-point exception flags either: without it GCC will not evaluate both sides
# of a select (q < 1 ? a : b, inside ? w : 0) and leaves the kernels' batch loops scalar and branchy.
# Values are unchanged: it allows no reassociation or contraction, only computing what may be unused.
add_compile_options(-fno-trapping-math)
if(MENISCUS_NATIVE AND NOT MENISCUS_SANITIZE)
  add_compile_options(-march=native)
endif()
if(MENISCUS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(MENISCUS_FUZZ AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  # Coverage for libFuzzer in every library the target links; the target adds -fsanitize=fuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined -g
                      -fsanitize-coverage-ignorelist=${CMAKE_CURRENT_SOURCE_DIR}/tests/fuzz/coverage_ignore.txt)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---- core: a shared library, so that run-time plugins share its registry -------------------------
file(GLOB MENISCUS_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/src/*.cpp)
add_library(meniscus_core SHARED ${MENISCUS_CORE_SOURCES})
add_library(meniscus::core ALIAS meniscus_core)
# Pair distances as Eigen's squaredNorm computes them (a sum of products, no FMA), in the vector
# select loop and its scalar fallback alike: the selected r is then bit-for-bit the same however
# the compiler schedules it.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/core/src/neighbours.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
target_include_directories(meniscus_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/core/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(meniscus_core
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json fmt::fmt OpenMP::OpenMP_CXX
  PRIVATE spdlog::spdlog ${CMAKE_DL_LIBS})
target_compile_definitions(meniscus_core PRIVATE
  MENISCUS_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
set_target_properties(meniscus_core PROPERTIES OUTPUT_NAME meniscus EXPORT_NAME core)

# ---- built-in plugins: one file (pair) each; adding one needs no edit here ----------------------
file(GLOB_RECURSE MENISCUS_PLUGIN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/plugins/*.cpp)
add_library(meniscus_plugins OBJECT ${MENISCUS_PLUGIN_SOURCES})
# The kernels' batch loops are bound by arithmetic, not memory (quintic spline on a Xeon Ice Lake
# server: about 1.3 ns per pair with 4-wide vectors, 1.0 with 8-wide), and GCC 12 tunes for 256-bit
# vectors (on that Xeon and on CPUs it does not know) even where -march=native enables AVX-512.
# Each lane computes what a scalar would, so W and f are unchanged, bit for bit.
if(MENISCUS_NATIVE AND NOT MENISCUS_SANITIZE AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  set(MENISCUS_KERNEL_SOURCES ${MENISCUS_PLUGIN_SOURCES})
  list(FILTER MENISCUS_KERNEL_SOURCES INCLUDE REGEX "/plugins/kernels/")
  set_source_files_properties(${MENISCUS_KERNEL_SOURCES} PROPERTIES COMPILE_OPTIONS -mprefer-vector-width=512)
endif()
target_link_libraries(meniscus_plugins PUBLIC meniscus_core)

# ---- the command line ------------------------------------------------------------------------------
add_executable(meniscus apps/meniscus/main.cpp apps/meniscus/matrix.cpp $<TARGET_OBJECTS:meniscus_plugins>)
target_link_libraries(meniscus PRIVATE meniscus_core spdlog::spdlog CLI11::CLI11)
set_target_properties(meniscus PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# ---- package config for out-of-tree plugins --------------------------------------------------------
include(CMakePackageConfigHelpers)
install(TARGETS meniscus_core EXPORT MeniscusTargets LIBRARY DESTINATION lib INCLUDES DESTINATION include)
install(DIRECTORY core/include/meniscus DESTINATION include)
# The installed binary finds libmeniscus.so beside it in any prefix, without LD_LIBRARY_PATH.
set_target_properties(meniscus PROPERTIES INSTALL_RPATH "$ORIGIN/../lib")
install(TARGETS meniscus RUNTIME DESTINATION bin)
install(EXPORT MeniscusTargets NAMESPACE meniscus:: DESTINATION lib/cmake/Meniscus)
configure_package_config_file(cmake/MeniscusConfig.cmake.in ${CMAKE_BINARY_DIR}/MeniscusConfig.cmake
  INSTALL_DESTINATION lib/cmake/Meniscus)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/MeniscusConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/MeniscusConfig.cmake ${CMAKE_BINARY_DIR}/MeniscusConfigVersion.cmake
  DESTINATION lib/cmake/Meniscus)
# The build tree is usable as a package too: -DMeniscus_DIR=<build dir>.
export(EXPORT MeniscusTargets NAMESPACE meniscus:: FILE ${CMAKE_BINARY_DIR}/MeniscusTargets.cmake)

if(MENISCUS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
elseif(MENISCUS_FUZZ)
  add_subdirectory(tests/fuzz)  # the fuzz build (scripts/fuzz.sh) needs no GoogleTest
endif()
if(MENISCUS_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "Google Benchmark not found: bench/ skipped (apt-get install libbenchmark-dev)")
  endif()
endif()
