cmake_minimum_required(VERSION 3.25)
project(semcage VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

option(SEMCAGE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SEMCAGE_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(SEMCAGE_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(SEMCAGE_BUILD_GL "Build the OpenGL renderer, headless screenshots and the desktop editor" ON)
option(SEMCAGE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SEMCAGE_WERROR "Treat every compiler warning as an error (CI's clang-14 build)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

if(SEMCAGE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-Wall> $<$<COMPILE_LANGUAGE:CXX>:-Wextra> $<$<COMPILE_LANGUAGE:CXX>:-Wpedantic>)
if(SEMCAGE_WERROR)
  add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-Werror>)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(TinyGLTF 2.7 REQUIRED)  # glTF 2.0 (libtinygltf-dev), in src/io/gltf_io.cpp only
find_library(SEMCAGE_STB stb REQUIRED)  # stb_image (libstb-dev): decodes textures for display
find_package(assimp 5 REQUIRED)  # other formats, read only (libassimp-dev), in src/io/assimp_import.cpp only
find_package(Threads REQUIRED)

# The core: geometry, coordinates, parts, selection, edits, scripts. Eigen and the standard
# library only -- no GL, XR, audio or GUI library may ever be linked here.
add_library(semcage_core
  src/core/mesh.cpp
  src/core/cage_check.cpp
  src/core/mean_value_coordinates.cpp
  src/core/green_coordinates.cpp
  src/core/sparse_weights.cpp
  src/core/weight_matrix.cpp
  src/core/harmonic_coordinates.cpp
  src/core/parts.cpp
  src/core/control_points.cpp
  src/core/edit_session.cpp
  src/core/selection_deformer.cpp
  src/core/memory.cpp
  src/core/command.cpp
)
target_include_directories(semcage_core PUBLIC ${PROJECT_SOURCE_DIR}/include PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(semcage_core PUBLIC Eigen3::Eigen Threads::Threads)

# Readers and writers: meshes (OBJ, OFF, PLY), weights (.coord, .scw), annotations (.triant).
add_library(semcage_io
  src/io/text_reader.cpp
  src/io/mesh_io.cpp
  src/io/weights_io.cpp
  src/io/annotations_io.cpp
  src/io/hash.cpp
  src/io/project.cpp
  src/io/session_file.cpp
  src/io/atomic_file.cpp
  src/io/obj_keeping.cpp
  src/io/gltf_io.cpp
  src/io/assimp_import.cpp
  src/io/asset_look.cpp
)
target_link_libraries(semcage_io PUBLIC semcage_core PRIVATE nlohmann_json::nlohmann_json TinyGLTF::TinyGLTF assimp::assimp ${SEMCAGE_STB})
target_include_directories(semcage_io PRIVATE ${PROJECT_SOURCE_DIR}/src)

# What the front ends show and how pointers pick, without GL: colours, camera, trackball, picking.
add_library(semcage_view
  src/view/appearance.cpp
  src/view/camera.cpp
)
target_link_libraries(semcage_view PUBLIC semcage_core)
target_include_directories(semcage_view PRIVATE ${PROJECT_SOURCE_DIR}/src)

add_subdirectory(src/image)
add_subdirectory(src/voice)  # optional: skipped with a message without PocketSphinx/PortAudio; adds apps/voice and tests/voice
add_subdirectory(src/gestures)
add_subdirectory(src/cage)  # optional: automatic cages with CGAL; skipped with a message without it
add_subdirectory(apps/common)  # the loading options the front ends share (semcage_app_options)
if(SEMCAGE_BUILD_GL)
  add_subdirectory(src/render_gl)
  add_subdirectory(apps/editor)
  add_subdirectory(apps/vr)  # semcage-vr (OpenXR) and its scripted test runtime; skipped without the OpenXR loader
endif()
add_subdirectory(apps/cli)

if(SEMCAGE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SEMCAGE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(SEMCAGE_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
