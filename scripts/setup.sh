#!/usr/bin/env bash
# One-command set-up for a fresh Debian 12 machine.
#   scripts/setup.sh demo   install the dependencies, build, run `semcage demo` on the bundled sample
#   scripts/setup.sh test   install the dependencies, check the format, build with GCC and run every
#                           test; build again with clang-14 (-Werror, ASan+UBSan, libFuzzer's
#                           coverage) and run the tests under the sanitizers and each fuzzer a little
# Each stage prints its time when it ends, so a slow stage shows in every CI log.
set -euo pipefail
cd "$(dirname "$0")/.."
mode="${1:-demo}"

packages=(cmake g++ make ninja-build pkg-config python3 ccache clang-format-14
          libeigen3-dev nlohmann-json3-dev libcli11-dev libpng-dev libtinygltf-dev libassimp-dev libstb-dev
          libglfw3-dev libimgui-dev python3-glad libegl-dev libegl1-mesa-dev libgl1-mesa-dri
          libgtest-dev libgmock-dev libbenchmark-dev
          clang-14 libclang-rt-14-dev
          libpocketsphinx-dev libsphinxbase-dev pocketsphinx-en-us portaudio19-dev espeak-ng sox pocketsphinx-testdata
          sphinxtrain sphinxbase-utils pocketsphinx
          libopenxr-dev libopenxr-loader1
          libcgal-dev libcgal-demo assimp-testmodels
          xvfb xdotool)

install_packages() {
  local missing=()
  for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  local sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  echo "installing: ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

jobs=$(nproc)
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
build() {  # build DIR [cmake args...]
  local dir="$1"; shift
  local gen=("${generator[@]}")
  [ -f "$dir/CMakeCache.txt" ] && gen=()  # a build folder keeps the generator it was made with
  cmake -S . -B "$dir" "${gen[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo "$@" >/dev/null
  cmake --build "$dir" -j"$jobs"
}

# stage NAME COMMAND...: runs COMMAND and prints how long it took.
stage() {
  local name="$1"; shift
  local start=$SECONDS
  echo "== $name"
  "$@"
  echo "== $name: done in $((SECONDS - start)) s"
}

# The test builds keep line tables only (-g1: file and line in every backtrace and sanitizer
# report) instead of full debug information: a third less compile time (auto_cage.cpp 69 -> 44 s,
# test_green_coordinates.cpp 21 -> 14 s with GCC 12), the same code.
lines_only=(-DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG")
gcc_tests() {
  build build "${lines_only[@]}" -DSEMCAGE_BUILD_TESTS=ON -DSEMCAGE_BUILD_BENCH=ON
}
run_tests() {  # run_tests DIR [ctest args...]
  local dir="$1"; shift
  (cd "$dir" && ctest --output-on-failure -j"$jobs" "$@")
}
# One clang-14 build serves the sanitizers, the fuzzers and the second compiler's warnings: the
# libraries, tests and fuzz targets share -fsanitize=address,undefined (and libFuzzer's coverage,
# -fsanitize=fuzzer-no-link), and every warning is an error.
clang_build() {
  build build-clang "${lines_only[@]}" -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_C_COMPILER=clang-14 -DSEMCAGE_WERROR=ON \
    -DSEMCAGE_SANITIZE=ON -DSEMCAGE_BUILD_FUZZ=ON -DSEMCAGE_BUILD_TESTS=ON -DSEMCAGE_BUILD_BENCH=OFF \
    -DSEMCAGE_BUILD_GL=OFF
}
sanitized_tests() {
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp" \
    run_tests build-clang
}
fuzz_one() {  # fuzz_one BUILD/fuzz/fuzz_NAME: 20 s of libFuzzer from its seeds, the last lines of its report
  local f="$1" name status=0
  name=$(basename "$f")
  mkdir -p "build-clang/corpus/$name"
  "$f" -max_total_time=20 -timeout=10 -rss_limit_mb=2048 -artifact_prefix="build-clang/artifacts/$name-" \
    "build-clang/corpus/$name" "fuzz/seeds/${name#fuzz_}" > "build-clang/artifacts/$name.log" 2>&1 || status=$?
  echo "$name:"
  tail -n "$([ $status -eq 0 ] && echo 2 || echo 60)" "build-clang/artifacts/$name.log"
  return $status
}
fuzzers() {  # one fuzzer a core at a time; any failure fails the stage
  mkdir -p build-clang/artifacts
  local pids=() f failed=0
  for f in build-clang/fuzz/fuzz_*; do
    [ -x "$f" ] || continue
    fuzz_one "$f" &
    pids+=($!)
    if [ ${#pids[@]} -ge "$jobs" ]; then
      wait "${pids[0]}" || failed=1
      pids=("${pids[@]:1}")
    fi
  done
  for p in "${pids[@]}"; do wait "$p" || failed=1; done
  return $failed
}

# The Khronos glTF validator (npm package gltf-validator, pinned in tools/gltf-validator), which the
# tests run on every glTF they write. Node.js and npm are on machines of this kind; Debian's
# packages are the fallback.
install_validator() {
  [ -f tools/gltf-validator/node_modules/gltf-validator/package.json ] && return 0
  if ! command -v npm > /dev/null; then
    local sudo=""
    [ "$(id -u)" -ne 0 ] && sudo="sudo"
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends nodejs npm
  fi
  (cd tools/gltf-validator && npm ci --no-audit --no-fund --loglevel=error)
}

stage "packages" install_packages
case "$mode" in
  demo)
    build build -DSEMCAGE_BUILD_TESTS=OFF -DSEMCAGE_BUILD_BENCH=OFF
    ./build/apps/cli/semcage demo -o semcage-demo
    ;;
  test)
    total=$SECONDS
    stage "glTF validator (npm)" install_validator
    stage "format (clang-format-14, .clang-format)" scripts/check_format.sh
    stage "GCC build: libraries, apps, tests, benchmarks" gcc_tests
    stage "tests" run_tests build
    stage "clang-14 build: -Werror, AddressSanitizer + UndefinedBehaviorSanitizer, fuzz targets" clang_build
    stage "clang-14 -Werror over what that build leaves out (OpenGL, editor, VR, benchmarks; front end only)" \
      scripts/clang_syntax_check.py build build-clang
    stage "the same tests under AddressSanitizer + UndefinedBehaviorSanitizer" sanitized_tests
    stage "fuzzers (libFuzzer), 20 s each" fuzzers
    echo "== all stages: $((SECONDS - total)) s"
    ;;
  *)
    echo "usage: $0 demo|test" >&2
    exit 2
    ;;
esac
