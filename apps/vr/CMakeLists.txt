# semcage-vr: the OpenXR front end (issue 6), and the scripted OpenXR test runtime it is tested
# against (tools/xr_test_runtime). Skipped with a message when the OpenXR loader is missing.
# Voice commands are built in when the voice library (src/voice, VoiceInput) is.
find_package(OpenXR CONFIG QUIET)
if(NOT OpenXR_FOUND)
  message(STATUS "semcage-vr (OpenXR) skipped: the OpenXR loader was not found (apt-get install libopenxr-dev)")
  return()
endif()
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(GLFW3 REQUIRED IMPORTED_TARGET glfw3)
find_package(X11 REQUIRED)
find_package(OpenGL REQUIRED COMPONENTS GLX)

# Everything but main(), so the tests can call the conversions directly.
add_library(semcage_vr STATIC
  xr_check.cpp
  xr_convert.cpp
  scene.cpp
  graphics_egl.cpp
  graphics_xlib.cpp
  xr_program.cpp
)
target_include_directories(semcage_vr PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# OpenXR structures are initialised as `XrFoo foo{XR_TYPE_FOO};` (every other member zeroed),
# the idiom of the specification and hello_xr; -Wextra would flag each one.
set(SEMCAGE_XR_COMPILE_OPTIONS $<$<COMPILE_LANGUAGE:CXX>:-Wno-missing-field-initializers> CACHE INTERNAL "")
target_compile_options(semcage_vr PRIVATE ${SEMCAGE_XR_COMPILE_OPTIONS})
target_link_libraries(semcage_vr PUBLIC OpenXR::openxr_loader semcage_render_gl semcage_gestures semcage_io
  semcage_view semcage_core PRIVATE PkgConfig::GLFW3 X11::X11 OpenGL::GLX)
if(TARGET semcage_voice AND EXISTS ${PROJECT_SOURCE_DIR}/include/semcage/voice/voice_input.h)
  target_link_libraries(semcage_vr PRIVATE semcage_voice)
  target_compile_definitions(semcage_vr PRIVATE SEMCAGE_VR_VOICE=1)
  message(STATUS "semcage-vr: with voice commands (semcage_voice)")
else()
  message(STATUS "semcage-vr: without voice commands (no semcage_voice with VoiceInput)")
endif()

add_executable(semcage-vr main.cpp)
target_link_libraries(semcage-vr PRIVATE semcage_app_options semcage_vr CLI11::CLI11)
install(TARGETS semcage-vr)

add_subdirectory(${PROJECT_SOURCE_DIR}/tools/xr_test_runtime ${PROJECT_BINARY_DIR}/tools/xr_test_runtime)
