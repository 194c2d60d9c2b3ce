find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(GLFW3 REQUIRED IMPORTED_TARGET glfw3)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)

# The editor's state and logic (editor.cpp: no window, no GL), a library of its own so the
# tests can drive it directly; the window and the headless renderer are the program.
add_library(semcage_editor_state STATIC editor.cpp)
target_include_directories(semcage_editor_state PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(semcage_editor_state PUBLIC semcage_gestures semcage_io semcage_view semcage_core)
# Voice commands where this build has them (src/voice is optional).
if(TARGET semcage_voice)
  target_link_libraries(semcage_editor_state PRIVATE semcage_voice)
  target_compile_definitions(semcage_editor_state PUBLIC SEMCAGE_HAVE_VOICE=1)
else()
  target_compile_definitions(semcage_editor_state PUBLIC SEMCAGE_HAVE_VOICE=0)
endif()
# "make a new cage" and --auto-cage where this build has automatic cages (CGAL, src/cage).
if(TARGET semcage_cage)
  target_link_libraries(semcage_editor_state PRIVATE semcage_cage)
  target_compile_definitions(semcage_editor_state PUBLIC SEMCAGE_HAVE_CAGE=1)
else()
  target_compile_definitions(semcage_editor_state PUBLIC SEMCAGE_HAVE_CAGE=0)
endif()

add_executable(semcage-editor main.cpp headless.cpp window.cpp)
target_link_libraries(semcage-editor PRIVATE semcage_app_options semcage_editor_state semcage_render_gl CLI11::CLI11
  PkgConfig::GLFW3 PkgConfig::IMGUI)
if(TARGET semcage_voice)
  target_link_libraries(semcage-editor PRIVATE semcage_voice)  # the window's Voice panel
endif()
install(TARGETS semcage-editor)
