# libFuzzer targets (configured only with -DSEMCAGE_BUILD_FUZZ=ON and clang):
#   cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++-14 -DSEMCAGE_BUILD_FUZZ=ON \
#         -DSEMCAGE_BUILD_TESTS=OFF -DSEMCAGE_BUILD_BENCH=OFF -DSEMCAGE_BUILD_GL=OFF
#   cmake --build build-fuzz -j2
#   mkdir -p build-fuzz/corpus/fuzz_command build-fuzz/artifacts
#   ./build-fuzz/fuzz/fuzz_command -max_total_time=60 -rss_limit_mb=2048 -timeout=10 \
#       -artifact_prefix=build-fuzz/artifacts/command- build-fuzz/corpus/fuzz_command fuzz/seeds/command
# Each fuzz_<name>.cpp here becomes build-fuzz/fuzz/fuzz_<name>; its seed inputs are in
# fuzz/seeds/<name>/.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SEMCAGE_BUILD_FUZZ needs clang for libFuzzer; configure with "
                      "-DCMAKE_CXX_COMPILER=clang++-14 (got ${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER})")
endif()

# UB must stop the run (so libFuzzer records the input), not just print a warning; and asserts --
# semcage's and Eigen's index checks -- stay on whatever the build type (-UNDEBUG).
set(SEMCAGE_FUZZ_SANITIZE -fsanitize=address,undefined -fno-sanitize-recover=undefined
                          -fno-omit-frame-pointer -UNDEBUG)

# The libraries under test: sanitizers plus libFuzzer's coverage instrumentation (without its
# main). Everything that links them (the fuzzers, and the CLI in this build tree) also links the
# sanitizer runtimes, which provide the coverage callbacks.
foreach(lib semcage_core semcage_io semcage_gestures)
  target_compile_options(${lib} PRIVATE ${SEMCAGE_FUZZ_SANITIZE} -fsanitize=fuzzer-no-link)
  target_link_options(${lib} INTERFACE -fsanitize=address,undefined)
endforeach()

set(SEMCAGE_FUZZERS fuzz_mesh_io fuzz_gltf fuzz_obj_keeping fuzz_weights_io fuzz_command fuzz_annotations_io fuzz_hand_stream)
foreach(fuzzer ${SEMCAGE_FUZZERS})
  add_executable(${fuzzer} ${fuzzer}.cpp)
  target_compile_options(${fuzzer} PRIVATE ${SEMCAGE_FUZZ_SANITIZE} -fsanitize=fuzzer)
  target_link_options(${fuzzer} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${fuzzer} PRIVATE semcage_gestures semcage_io semcage_core)
endforeach()
# The glTF parser itself is Debian's libtinygltf (not instrumented); the fuzzer drives semcage's
# flattening and writing through it.
