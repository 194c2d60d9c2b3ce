# Tests of semcage-vr against the scripted OpenXR test runtime (tools/xr_test_runtime), and of
# the conversions from OpenXR's types. The sources are .cc so that the GLOB of *.cpp in
# tests/CMakeLists.txt (semcage_tests, built without GL or OpenXR) does not take them.
if(NOT TARGET semcage-vr)
  return()
endif()
add_executable(semcage_vr_tests test_vr_app.cc test_xr_convert.cc ${PROJECT_SOURCE_DIR}/tools/xr_test_runtime/script.cpp
               ${PROJECT_SOURCE_DIR}/tests/gestures/gesture_scenarios.cpp)
target_compile_options(semcage_vr_tests PRIVATE ${SEMCAGE_XR_COMPILE_OPTIONS})
target_include_directories(semcage_vr_tests PRIVATE ${PROJECT_SOURCE_DIR}/tools/xr_test_runtime)
target_link_libraries(semcage_vr_tests PRIVATE semcage_vr semcage_gestures semcage_io semcage_view semcage_core)
target_compile_definitions(semcage_vr_tests PRIVATE
  SEMCAGE_VR="$<TARGET_FILE:semcage-vr>"
  SEMCAGE_XR_TEST_RUNTIME_JSON="${SEMCAGE_XR_TEST_RUNTIME_JSON}")
find_program(SEMCAGE_XVFB Xvfb)
if(SEMCAGE_XVFB)
  target_compile_definitions(semcage_vr_tests PRIVATE SEMCAGE_HAVE_XVFB=1)
endif()
if(TARGET semcage_voice AND EXISTS ${PROJECT_SOURCE_DIR}/include/semcage/voice/voice_input.h)
  target_compile_definitions(semcage_vr_tests PRIVATE SEMCAGE_VR_VOICE=1)
  target_link_libraries(semcage_vr_tests PRIVATE semcage_voice)
endif()
add_dependencies(semcage_vr_tests semcage-vr semcage_xr_test_runtime)
semcage_test_program(semcage_vr_tests)
