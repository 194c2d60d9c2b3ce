# A test program of its own (the main one globs tests/ but leaves voice/ out), so the rest
# builds and runs without PocketSphinx. The speech tests make their audio at run time with
# espeak-ng and sox and skip, reported as skipped, when either is missing.
find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB SEMCAGE_VOICE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(semcage_voice_tests ${SEMCAGE_VOICE_TEST_SOURCES})
target_link_libraries(semcage_voice_tests PRIVATE semcage_voice semcage_io semcage_core semcage::pocketsphinx GTest::gtest GTest::gtest_main)
get_filename_component(_semcage_seed "${PROJECT_SOURCE_DIR}/../shared/data/seed" ABSOLUTE)
target_compile_definitions(semcage_voice_tests PRIVATE
  SEMCAGE_SEED_DIR="${_semcage_seed}"
  SEMCAGE_SAMPLE_DIR="${PROJECT_SOURCE_DIR}/data/sample"
  SEMCAGE_VOICE_CLI="$<TARGET_FILE:semcage-voice>")
add_dependencies(semcage_voice_tests semcage-voice)
gtest_discover_tests(semcage_voice_tests DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS voice SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" TIMEOUT 600
             ENVIRONMENT "XDG_STATE_HOME=${PROJECT_BINARY_DIR}/test-state")
