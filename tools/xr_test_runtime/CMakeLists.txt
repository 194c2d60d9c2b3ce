# The scripted OpenXR test runtime (docs/vr.md): a shared library the OpenXR loader loads when
# XR_RUNTIME_JSON names the manifest generated here. It plays a hand stream as the headset's
# tracking and logs what the application submitted. It compiles the hand-stream reader into
# itself (position-independent, symbols hidden) rather than linking the static gesture library.
add_library(semcage_xr_test_runtime SHARED
  runtime.cpp
  script.cpp
  ${PROJECT_SOURCE_DIR}/src/gestures/hand_stream.cpp
  ${PROJECT_SOURCE_DIR}/src/gestures/hand.cpp
  ${PROJECT_SOURCE_DIR}/src/core/memory.cpp
)
target_include_directories(semcage_xr_test_runtime PRIVATE ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
# OpenXR's headers only: the loader is the app's business; GL comes from the app's binding at
# run time.
target_link_libraries(semcage_xr_test_runtime PRIVATE OpenXR::headers Eigen3::Eigen ${CMAKE_DL_LIBS})
set_target_properties(semcage_xr_test_runtime PROPERTIES
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON POSITION_INDEPENDENT_CODE ON)
target_link_options(semcage_xr_test_runtime PRIVATE -Wl,--no-undefined)
target_compile_options(semcage_xr_test_runtime PRIVATE ${SEMCAGE_XR_COMPILE_OPTIONS})

# The runtime's manifest (the loader's runtime manifest format 1.0.0).
set(SEMCAGE_XR_TEST_RUNTIME_JSON ${PROJECT_BINARY_DIR}/tools/xr_test_runtime/semcage_xr_test_runtime.json
    CACHE INTERNAL "manifest of the scripted OpenXR test runtime")
file(GENERATE OUTPUT ${SEMCAGE_XR_TEST_RUNTIME_JSON} CONTENT
"{
  \"file_format_version\": \"1.0.0\",
  \"runtime\": {
    \"name\": \"semcage scripted test runtime\",
    \"library_path\": \"$<TARGET_FILE:semcage_xr_test_runtime>\"
  }
}
")
