find_package(GTest REQUIRED)
# Tests may reach the internals (src/) as well as the public headers (include/).
include_directories(${PROJECT_SOURCE_DIR}/src)
include(GoogleTest)

# The authors' seed models live outside the repository; tests that need them skip, loudly.
get_filename_component(SEMCAGE_SEED_DIR "${PROJECT_SOURCE_DIR}/../shared/data/seed" ABSOLUTE)

function(semcage_test_program name)
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    SEMCAGE_SEED_DIR="${SEMCAGE_SEED_DIR}"
    SEMCAGE_SAMPLE_DIR="${PROJECT_SOURCE_DIR}/data/sample"
    SEMCAGE_CLI="$<TARGET_FILE:semcage>"
    SEMCAGE_WITH_XVFB="${PROJECT_SOURCE_DIR}/tests/with-xvfb"
    SEMCAGE_GLTF_VALIDATOR="${PROJECT_SOURCE_DIR}/tools/gltf-validator/validate.js")
  add_dependencies(${name} semcage)
  # A skipped test is reported as skipped, never as passed. XDG_STATE_HOME: the programs under
  # test keep their state (autosaves, the voice enrolment) in the build tree, never the user's.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]"
                       ENVIRONMENT "XDG_STATE_HOME=${PROJECT_BINARY_DIR}/test-state")
endfunction()

# Files mirror src/ (tests/core/test_x.cpp tests src/core/x.*). GL tests are a program of their
# own so the rest builds and runs without a GL stack.
file(GLOB_RECURSE SEMCAGE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER SEMCAGE_TEST_SOURCES EXCLUDE REGEX "/(render_gl|apps/editor|voice|cage)/")
add_executable(semcage_tests ${SEMCAGE_TEST_SOURCES})
target_link_libraries(semcage_tests PRIVATE semcage_gestures semcage_view semcage_io semcage_core TinyGLTF::TinyGLTF)
semcage_test_program(semcage_tests)
if(TARGET semcage_cage)
  add_subdirectory(cage)  # automatic cages (CGAL): a program of its own so semcage_tests builds without CGAL
endif()

if(SEMCAGE_BUILD_GL)
  file(GLOB SEMCAGE_GL_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/render_gl/*.cpp
       ${CMAKE_CURRENT_SOURCE_DIR}/apps/editor/*.cpp)
  add_executable(semcage_gl_tests ${SEMCAGE_GL_TEST_SOURCES})
  target_link_libraries(semcage_gl_tests PRIVATE semcage_editor_state semcage_render_gl semcage_io semcage_view semcage_core)
  target_compile_definitions(semcage_gl_tests PRIVATE SEMCAGE_EDITOR="$<TARGET_FILE:semcage-editor>")
  if(TARGET semcage_voice)
    target_compile_definitions(semcage_gl_tests PRIVATE SEMCAGE_HAVE_VOICE=1)
    target_link_libraries(semcage_gl_tests PRIVATE semcage_voice)
  endif()
  if(TARGET semcage_cage)
    target_compile_definitions(semcage_gl_tests PRIVATE SEMCAGE_HAVE_CAGE=1)
  endif()
  add_dependencies(semcage_gl_tests semcage-editor)
  semcage_test_program(semcage_gl_tests)
  add_subdirectory(vr)  # semcage-vr against the scripted OpenXR test runtime (when built)
endif()
