#!/usr/bin/env bash
# Installs the Debian 12 packages synmov needs, only those that are missing. Idempotent.
set -euo pipefail
pkgs=(build-essential cmake pkg-config ninja-build clang libclang-rt-14-dev clang-format
      python3-numpy python3-opencv python3-pytest  # tests/python: outputs read as users read them
      pybind11-dev python3-dev  # python/: the Python module (docs/python.md)
      python3-venv python3-pip python3-setuptools python3-wheel  # pip install . (docs/python.md)
      libglm-dev libopenimageio-dev doctest-dev nlohmann-json3-dev
      libosmesa6-dev libembree-dev libssl-dev
      qemu-user openimageio-tools  # tests/repro/qemu_repro.sh: qemu-x86_64, iinfo
      fonts-dejavu-core  # DejaVuSans.ttf: the text of synmov score's plots (score/src/plot.cpp)
      slurm-wlm munge  # tests/slurm/: a real slurmctld + slurmd run a sharded dataset
      libgrpc++-dev libprotobuf-dev protobuf-compiler protobuf-compiler-grpc  # serve/: gRPC server
      python3-grpcio python3-protobuf)  # serve/python: the Python client, tests/python serve tests
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "synmov: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
