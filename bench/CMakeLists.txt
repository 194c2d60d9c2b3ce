find_package(benchmark REQUIRED)
include_directories(${PROJECT_SOURCE_DIR}/src)  # benchmarks may time internals too

# semcage_bench: mean value coordinates (a plain single-threaded transcription of Ju et al. 2005
# and semcage::mean_value_coordinates side by side, reported as their ratio, for each kernel on 1
# and 2 threads), the per-frame product V = W * C, and loading weights from .scw and .coord. Run
# it from anywhere (docs/performance.md):
#   ./build/bench/semcage_bench
#   ./build/bench/semcage_bench --benchmark_filter=BM_WeightsLarge    (1M points, 8 GB)
add_executable(semcage_bench bench_mean_value_coordinates.cpp)
target_link_libraries(semcage_bench PRIVATE semcage_io semcage_core benchmark::benchmark)

# The authors' seed models live outside the repository; their benchmarks report an error (and the
# bundled critter sample still runs) when they are missing.
get_filename_component(SEMCAGE_BENCH_SEED_DIR "${PROJECT_SOURCE_DIR}/../shared/data/seed" ABSOLUTE)
target_compile_definitions(semcage_bench PRIVATE
  SEMCAGE_SEED_DIR="${SEMCAGE_BENCH_SEED_DIR}"
  SEMCAGE_SAMPLE_DIR="${PROJECT_SOURCE_DIR}/data/sample")

# semcage_render_bench: frame time of the renderer (teapot, 1280x720, offscreen) against an
# empty frame measured in the same run.
if(SEMCAGE_BUILD_GL)
  add_executable(semcage_render_bench bench_render.cpp)
  target_link_libraries(semcage_render_bench PRIVATE semcage_render_gl semcage_io semcage_view semcage_core
    benchmark::benchmark)
  target_compile_definitions(semcage_render_bench PRIVATE SEMCAGE_SEED_DIR="${SEMCAGE_BENCH_SEED_DIR}")
endif()

# semcage_gesture_bench: per-frame cost of the gesture recogniser for two hands (target <= 0.05
# ms) against a frame copy and the 1€ filtering alone, measured in the same run; fails if the
# recogniser allocates in steady state.
#   ./build/bench/semcage_gesture_bench --benchmark_min_time=0.5
add_executable(semcage_gesture_bench bench_gestures.cpp)
target_link_libraries(semcage_gesture_bench PRIVATE semcage_gestures semcage_core benchmark::benchmark)

# semcage_edit_bench: one frame of an interactive edit through SelectionDeformer (O(#V)) against
# the memory-bandwidth floor (a STREAM-like triad) and the dense W * C product, in the same run.
#   ./build/bench/semcage_edit_bench
add_executable(semcage_edit_bench bench_edits.cpp)
target_link_libraries(semcage_edit_bench PRIVATE semcage_core benchmark::benchmark)

# semcage_vr_bench: the VR app's per-frame CPU time (Scene: tracking, gestures, edit preview,
# uploads, both eyes) on the scripted demo session, with tracking-only and drawing-only runs of
# the same frames, against the 11.1 ms of a 90 Hz frame.
#   ./build/bench/semcage_vr_bench
if(TARGET semcage_vr)
  add_executable(semcage_vr_bench bench_vr_frame.cpp)
  target_compile_options(semcage_vr_bench PRIVATE ${SEMCAGE_XR_COMPILE_OPTIONS})
  target_link_libraries(semcage_vr_bench PRIVATE semcage_vr semcage_render_gl semcage_gestures semcage_io semcage_core
    benchmark::benchmark)
  target_compile_definitions(semcage_vr_bench PRIVATE SEMCAGE_SEED_DIR="${SEMCAGE_BENCH_SEED_DIR}"
    SEMCAGE_SAMPLE_DIR="${PROJECT_SOURCE_DIR}/data/sample")
endif()

# semcage_io_bench: loading and saving a 1M-triangle .glb against the same geometry as binary PLY,
# in the same run (ratio; target <= 2).
#   ./build/bench/semcage_io_bench
add_executable(semcage_io_bench bench_mesh_io.cpp)
target_link_libraries(semcage_io_bench PRIVATE semcage_io semcage_core benchmark::benchmark)

# semcage_green_bench: Green coordinates (a plain single-threaded transcription of Lipman et al.
# 2008, Algorithm 1, and semcage::green_coordinates side by side, reported as their ratio, for
# each kernel on 1 and 2 threads), on points inside the cage (docs/performance.md):
#   ./build/bench/semcage_green_bench
#   ./build/bench/semcage_green_bench --benchmark_filter=BM_GreenLarge    (1M points, 4.8 GB)
add_executable(semcage_green_bench bench_green_coordinates.cpp)
target_link_libraries(semcage_green_bench PRIVATE semcage_io semcage_core benchmark::benchmark)
target_compile_definitions(semcage_green_bench PRIVATE
  SEMCAGE_SEED_DIR="${SEMCAGE_BENCH_SEED_DIR}"
  SEMCAGE_SAMPLE_DIR="${PROJECT_SOURCE_DIR}/data/sample")
