#!/usr/bin/env bash
# Installs the Debian 12 packages spa-marl needs, only those missing. Needs root (or sudo).
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache pkg-config
  libtorch-dev libeigen3-dev libcli11-dev libspdlog-dev nlohmann-json3-dev catch2
  # Debian's LibTorch calls the system BLAS; the reference BLAS is ~3x slower on our sizes
  libopenblas0-openmp
  # the Python package spa_marl and its tests; python3-torch for TrainedPolicy.to_torch(),
  # python3-cloudpickle for the test that copies envs the way multiprocessing wrappers do
  python3-dev pybind11-dev python3-numpy python3-pytest python3-torch python3-cloudpickle
  # rsvg-convert, to look at the SVG figures as PNG
  librsvg2-bin
)

# --tests: also what only the test suite needs: headless chromium loads the report's page;
# python3-onnx's checker and ONNX Runtime (onnxruntime-node from the npm registry, below) read
# the exported ONNX actors
tests=no
if [ "${1:-}" = "--tests" ]; then
  tests=yes
  # protoc, python3-protobuf and python3-absl: TensorBoard's own event-file reader
  # (tests/tensorboard_test.sh) from its sources
  packages=(chromium fonts-dejavu-core python3-onnx protobuf-compiler python3-protobuf python3-absl)
  command -v node > /dev/null || packages+=(nodejs)
  command -v npm > /dev/null || packages+=(npm)
fi

# onnxruntime-node into the cache the ONNX tests read (tests/onnx_export_test.sh), once.
# --ignore-scripts: its install script only fetches the CUDA provider (from nuget.org); the CPU
# runtime is in the npm package itself
install_ort() {
  local dir="${SPA_ORT_DIR:-${XDG_CACHE_HOME:-$HOME/.cache}/spa-marl/onnxruntime-node}"
  [ -f "$dir/node_modules/onnxruntime-node/package.json" ] && return 0
  echo "setup: installing onnxruntime-node@${SPA_ORT_VERSION:-1.31.1} into $dir" >&2
  mkdir -p "$dir"
  npm install --silent --no-audit --no-fund --ignore-scripts --prefix "$dir" "onnxruntime-node@${SPA_ORT_VERSION:-1.31.1}" >&2
}

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  as_root=()
  [ "$(id -u)" -eq 0 ] || as_root=(sudo)
  "${as_root[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${as_root[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi
if [ "$tests" = yes ]; then
  install_ort
fi
