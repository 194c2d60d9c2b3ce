# The OpenGL 3.3 core renderer shared by the desktop editor, headless screenshots and (per eye)
# the VR app. The GL/EGL loader is generated at build time by Debian's python3-glad from the
# Khronos XML it ships (--reproducible: never the network).
find_program(GLAD_EXECUTABLE glad REQUIRED)
set(GLAD_OUT ${CMAKE_CURRENT_BINARY_DIR}/glad)
add_custom_command(
  OUTPUT ${GLAD_OUT}/src/gl.c ${GLAD_OUT}/src/egl.c ${GLAD_OUT}/include/glad/gl.h ${GLAD_OUT}/include/glad/egl.h
  COMMAND ${GLAD_EXECUTABLE} --quiet --reproducible --api gl:core=3.3,egl=1.5 --out-path ${GLAD_OUT} c --loader
  COMMENT "Generating the GL 3.3 core and EGL 1.5 loader with glad"
  VERBATIM)
add_library(semcage_glad STATIC ${GLAD_OUT}/src/gl.c ${GLAD_OUT}/src/egl.c)
target_include_directories(semcage_glad SYSTEM PUBLIC ${GLAD_OUT}/include)
target_link_libraries(semcage_glad PUBLIC ${CMAKE_DL_LIBS})
set_target_properties(semcage_glad PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Dear ImGui for the text panel's glyphs (its font atlas only: the VR front end's in-scene text).
find_package(PkgConfig REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
add_library(semcage_render_gl
  renderer.cpp
  headless.cpp
  session_renderer.cpp
  text_panel.cpp
)
target_include_directories(semcage_render_gl PUBLIC ${PROJECT_SOURCE_DIR}/include PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(semcage_render_gl PUBLIC semcage_image semcage_view semcage_core semcage_glad PRIVATE PkgConfig::IMGUI)
