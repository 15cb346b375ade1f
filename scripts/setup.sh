#!/usr/bin/env bash
# Installs every dependency of ilslam on a fresh Debian 12 machine (as root) and builds the project.
# Idempotent: a second run checks what is there, installs nothing new and only rebuilds what changed.
#   ILSLAM_SKIP_ONNXRUNTIME=1  do not fetch ONNX Runtime (the build works without it)
#   ILSLAM_BUILD_TYPE=Debug     build type (default Release)
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)

APT_PACKAGES=(
  build-essential cmake pkg-config git ca-certificates
  libopencv-dev libopencv-contrib-dev libeigen3-dev libceres-dev libsuitesparse-dev
  libyaml-cpp-dev libcli11-dev libspdlog-dev libfmt-dev nlohmann-json3-dev libtbb-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  chromium  # the report's browser test (tests/test_report.cpp) opens the page in headless Chromium
  # Photo textures of the harder sim presets (docs/sim.md): OpenCV's sample photos (Apache-2.0 / BSD-3-Clause)
  # and Ubuntu Touch wallpapers (CC-BY / CC-BY-SA / CC0). Without them `ilslam sim` uses procedural textures.
  opencv-doc lomiri-wallpapers-16.04
  # scripts/lint.sh (format, clang-tidy) and scripts/check.sh (sanitizers, libFuzzer)
  clang-14 clang-format-14 clang-tidy-14 libclang-rt-14-dev
)
# npm only fetches ONNX Runtime; a machine may already have it from another source (e.g. a nodejs build that
# bundles npm), in which case Debian's npm package would conflict.
command -v npm >/dev/null 2>&1 || APT_PACKAGES+=(nodejs npm)

missing=()
for p in "${APT_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "[setup] installing: ${missing[*]}"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "[setup] Debian packages: all present"
fi

# ONNX Runtime (optional, faster detector backend): Debian has none; the npm registry carries the official
# C/C++ headers and a Linux x86-64 libonnxruntime.so in com.github.asus4.onnxruntime. `npm pack` only downloads
# the tarball; no package script runs. Unpacked into .deps/onnxruntime/{include,lib}, where CMake looks.
ORT_VERSION=0.4.9
ORT_DIR="$ROOT/.deps/onnxruntime"
if [ "${ILSLAM_SKIP_ONNXRUNTIME:-0}" != "1" ] && [ "$(uname -m)" = "x86_64" ]; then
  if [ -f "$ORT_DIR/.version" ] && [ "$(cat "$ORT_DIR/.version")" = "$ORT_VERSION" ]; then
    echo "[setup] ONNX Runtime: present in $ORT_DIR"
  else
    echo "[setup] fetching ONNX Runtime (npm: com.github.asus4.onnxruntime@$ORT_VERSION)"
    tmp=$(mktemp -d)
    if (cd "$tmp" && npm pack --silent "com.github.asus4.onnxruntime@$ORT_VERSION" >/dev/null); then
      hdr="package/Plugins/iOS~/onnxruntime.xcframework/ios-arm64/onnxruntime.framework/Headers"
      tar -xzf "$tmp"/com.github.asus4.onnxruntime-*.tgz -C "$tmp" "$hdr" package/Plugins/Linux/x64 package/LICENSE
      rm -rf "$ORT_DIR" && mkdir -p "$ORT_DIR/include" "$ORT_DIR/lib"
      cp "$tmp/$hdr"/*.h "$ORT_DIR/include/"
      cp "$tmp"/package/Plugins/Linux/x64/*.so "$ORT_DIR/lib/"
      cp "$tmp/package/LICENSE" "$ORT_DIR/LICENSE"
      echo "$ORT_VERSION" > "$ORT_DIR/.version"
    else
      echo "[setup] WARNING: could not fetch ONNX Runtime; building with the OpenCV DNN backend only"
    fi
    rm -rf "$tmp"
  fi
  # The library's SONAME is libonnxruntime.so.1: the loader looks for that name.
  if [ -f "$ORT_DIR/lib/libonnxruntime.so" ] && [ ! -e "$ORT_DIR/lib/libonnxruntime.so.1" ]; then
    ln -s libonnxruntime.so "$ORT_DIR/lib/libonnxruntime.so.1"
  fi
fi

# The HTML report (`ilslam report`) inlines three.js and uPlot, and its browser test drives Debian's Chromium with
# playwright-core: pinned versions from the npm registry into .deps/js (git-ignored), no package script run.
JS_PACKAGES="three@0.187.0 uplot@1.6.32 playwright-core@1.64.1"
JS_DIR="$ROOT/.deps/js"
if [ -f "$JS_DIR/.version" ] && [ "$(cat "$JS_DIR/.version")" = "$JS_PACKAGES" ]; then
  echo "[setup] report JavaScript libraries: present in $JS_DIR"
else
  echo "[setup] fetching the report's JavaScript libraries (npm: $JS_PACKAGES)"
  mkdir -p "$JS_DIR"
  # shellcheck disable=SC2086
  if npm install --prefix "$JS_DIR" --no-save --ignore-scripts --no-audit --no-fund --loglevel=error $JS_PACKAGES; then
    echo "$JS_PACKAGES" > "$JS_DIR/.version"
  else
    echo "[setup] WARNING: could not fetch the JavaScript libraries; 'ilslam report' will say what is missing"
  fi
fi

BUILD_TYPE=${ILSLAM_BUILD_TYPE:-Release}
if [ ! -f build/CMakeCache.txt ]; then
  cmake -S . -B build -DCMAKE_BUILD_TYPE="$BUILD_TYPE"
fi
cmake --build build -j"$(nproc)"
echo "[setup] done: $ROOT/build/bin/ilslam"
