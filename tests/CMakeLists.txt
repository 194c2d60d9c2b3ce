find_package(GTest REQUIRED)
include(GoogleTest)

# One test program; files mirror src/ (tests/core/test_x.cpp tests src/core/x.*).
file(GLOB_RECURSE SEMCAGE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(semcage_tests ${SEMCAGE_TEST_SOURCES})
target_link_libraries(semcage_tests PRIVATE semcage_io semcage_core GTest::gtest GTest::gtest_main
  nlohmann_json::nlohmann_json)
target_include_directories(semcage_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

# The authors' seed models live outside the repository; tests that need them skip, loudly.
get_filename_component(SEMCAGE_SEED_DIR "${PROJECT_SOURCE_DIR}/../shared/data/seed" ABSOLUTE)
target_compile_definitions(semcage_tests PRIVATE
  SEMCAGE_SEED_DIR="${SEMCAGE_SEED_DIR}"
  SEMCAGE_SAMPLE_DIR="${PROJECT_SOURCE_DIR}/data/sample"
  SEMCAGE_CLI="$<TARGET_FILE:semcage>")
add_dependencies(semcage_tests semcage)

# A skipped test is reported as skipped, never as passed.
gtest_discover_tests(semcage_tests
  DISCOVERY_TIMEOUT 60
  PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
