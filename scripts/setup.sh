#!/usr/bin/env bash
# One-command set-up for a fresh Debian 12 machine.
#   scripts/setup.sh demo   install the dependencies, build, run `semcage demo` on the bundled sample
#   scripts/setup.sh test   install the dependencies, build, run every test (also under ASan+UBSan)
#                           and a short run of each fuzzer
set -euo pipefail
cd "$(dirname "$0")/.."
mode="${1:-demo}"

packages=(cmake g++ make pkg-config python3 ccache
          libeigen3-dev nlohmann-json3-dev libcli11-dev libpng-dev
          libglfw3-dev libimgui-dev python3-glad libegl-dev libegl1-mesa-dev libgl1-mesa-dri
          libgtest-dev libgmock-dev libbenchmark-dev
          clang-14 libclang-rt-14-dev
          libpocketsphinx-dev libsphinxbase-dev pocketsphinx-en-us portaudio19-dev espeak-ng sox pocketsphinx-testdata
          sphinxtrain sphinxbase-utils pocketsphinx
          libopenxr-dev libopenxr-loader1
          libcgal-dev libcgal-demo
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
build() {  # build DIR [cmake args...]
  local dir="$1"; shift
  cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo "$@" >/dev/null
  cmake --build "$dir" -j"$jobs"
}

install_packages
case "$mode" in
  demo)
    build build -DSEMCAGE_BUILD_TESTS=OFF -DSEMCAGE_BUILD_BENCH=OFF
    ./build/apps/cli/semcage demo -o semcage-demo
    ;;
  test)
    build build -DSEMCAGE_BUILD_TESTS=ON -DSEMCAGE_BUILD_BENCH=ON
    (cd build && ctest --output-on-failure -j"$jobs")
    echo "== the same tests under AddressSanitizer + UndefinedBehaviorSanitizer"
    build build-asan -DSEMCAGE_SANITIZE=ON -DSEMCAGE_BUILD_BENCH=OFF -DSEMCAGE_BUILD_GL=OFF
    (cd build-asan && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
       ctest --output-on-failure -j"$jobs")
    echo "== fuzzers (libFuzzer, clang-14), 20 s each"
    build build-fuzz -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_C_COMPILER=clang-14 -DSEMCAGE_BUILD_FUZZ=ON \
      -DSEMCAGE_BUILD_TESTS=OFF -DSEMCAGE_BUILD_BENCH=OFF -DSEMCAGE_BUILD_GL=OFF
    mkdir -p build-fuzz/artifacts
    for f in build-fuzz/fuzz/fuzz_*; do
      [ -x "$f" ] || continue
      name=$(basename "$f")
      mkdir -p "build-fuzz/corpus/$name"
      "$f" -max_total_time=20 -timeout=10 -rss_limit_mb=2048 -artifact_prefix="build-fuzz/artifacts/$name-" \
        "build-fuzz/corpus/$name" "fuzz/seeds/${name#fuzz_}" 2>&1 | tail -n 2
    done
    ;;
  *)
    echo "usage: $0 demo|test" >&2
    exit 2
    ;;
esac
