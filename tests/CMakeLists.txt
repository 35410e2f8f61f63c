find_package(GTest REQUIRED)
include(GoogleTest)

# Unit and validation tests: every tests/unit/*.cpp joins one executable; add a file, nothing else.
file(GLOB MENISCUS_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp)
add_executable(meniscus_tests ${MENISCUS_UNIT_TESTS} $<TARGET_OBJECTS:meniscus_plugins>)
target_link_libraries(meniscus_tests PRIVATE meniscus_core GTest::gtest GTest::gtest_main)
target_compile_definitions(meniscus_tests PRIVATE
  MENISCUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MENISCUS_TEST_TMP="${CMAKE_BINARY_DIR}/test_tmp"
  MENISCUS_BINARY="$<TARGET_FILE:meniscus>")
# ctest runs tests in parallel (-j): one OpenMP thread each avoids oversubscribing the cores.
gtest_discover_tests(meniscus_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit ENVIRONMENT "OMP_NUM_THREADS=1")

# An out-of-tree plugin built against this build tree, loaded at run time.
add_test(NAME external_plugin
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/external_plugin.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR} $<TARGET_FILE:meniscus>)
set_tests_properties(external_plugin PROPERTIES LABELS unit TIMEOUT 300 ENVIRONMENT "OMP_NUM_THREADS=1")
add_test(NAME install_prefix
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_prefix.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(install_prefix PROPERTIES LABELS unit TIMEOUT 300 ENVIRONMENT "OMP_NUM_THREADS=1")

# Fuzzing of the loaders: the corpus replay (ctest fuzz_corpus_replay, label unit) always; the
# libFuzzer target with -DMENISCUS_FUZZ=ON and clang.
add_subdirectory(fuzz)

# Matrix tests (label `matrix`): `meniscus matrix` itself, the health criteria, and every scheme x
# kernel on small, short scenes.
file(GLOB MENISCUS_MATRIX_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/matrix/*.cpp)
add_executable(meniscus_matrix_tests ${MENISCUS_MATRIX_TESTS} $<TARGET_OBJECTS:meniscus_plugins>)
target_include_directories(meniscus_matrix_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/unit)
target_link_libraries(meniscus_matrix_tests PRIVATE meniscus_core GTest::gtest GTest::gtest_main)
target_compile_definitions(meniscus_matrix_tests PRIVATE
  MENISCUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MENISCUS_TEST_TMP="${CMAKE_BINARY_DIR}/test_tmp"
  MENISCUS_BINARY="$<TARGET_FILE:meniscus>")
add_dependencies(meniscus_matrix_tests meniscus)
gtest_discover_tests(meniscus_matrix_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS matrix ENVIRONMENT "OMP_NUM_THREADS=1")

# Code shape (issue 36): no function in core/src or apps over 150 lines; the checker itself must see
# a function over a limit (machine_load, 18 lines, against a limit of 10).
find_program(MENISCUS_PYTHON3 NAMES python3)
if(MENISCUS_PYTHON3)
  add_test(NAME function_lengths
    COMMAND ${MENISCUS_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/function_lengths.py --limit 150
            ${PROJECT_SOURCE_DIR}/core/src ${PROJECT_SOURCE_DIR}/apps)
  add_test(NAME function_lengths_sees_a_long_function
    COMMAND ${MENISCUS_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/function_lengths.py --limit 10 ${PROJECT_SOURCE_DIR}/core/src/machine.cpp)
  set_tests_properties(function_lengths function_lengths_sees_a_long_function PROPERTIES LABELS unit TIMEOUT 60)
  set_tests_properties(function_lengths_sees_a_long_function PROPERTIES WILL_FAIL TRUE)
endif()
