#!/bin/bash
# Sets up odeatlas on a fresh Debian 12 machine: installs the packages it needs, builds it, then
# runs the demo (`setup.sh demo`) or the whole test suite (`setup.sh test`, what CI runs).
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-demo}
case $mode in demo | test) ;; *) echo "usage: deploy/setup.sh demo|test" >&2; exit 2 ;; esac

sudo=""
[ "$(id -u)" -eq 0 ] || sudo=sudo
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -q
$sudo apt-get install -y -q --no-install-recommends \
  build-essential cmake ninja-build git pkg-config \
  libopenmpi-dev openmpi-bin libhdf5-openmpi-dev hdf5-tools \
  libspdlog-dev libfmt-dev libgtest-dev libgmock-dev libcli11-dev libtomlplusplus-dev \
  libpng-dev libfreetype-dev fonts-dejavu-core nlohmann-json3-dev \
  python3 python3-h5py python3-numpy python3-scipy python3-matplotlib \
  python3-xarray python3-h5netcdf python3-netcdf4 netcdf-bin
if [ "$mode" = test ]; then
  # The deployment tests run a real one-node SLURM and network-namespace "nodes". Keep the
  # packages' scripts from starting daemons (the tests start their own): policy-rc.d says no.
  made_policy=0
  if [ ! -e /usr/sbin/policy-rc.d ]; then
    printf '#!/bin/sh\nexit 101\n' | $sudo tee /usr/sbin/policy-rc.d >/dev/null
    $sudo chmod 755 /usr/sbin/policy-rc.d
    made_policy=1
  fi
  $sudo apt-get install -y -q --no-install-recommends slurm-wlm slurmctld slurmd slurm-client munge iproute2 \
    libboost-dev  # Boost.odeint: only the CPU benchmark (tests/bench) compares against it
  if [ $made_policy = 1 ]; then $sudo rm -f /usr/sbin/policy-rc.d; fi
fi

# Open MPI refuses root and more ranks than cores unless told; tests start a few ranks.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
jobs=$(nproc)

cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DODEATLAS_CUDA=OFF
cmake --build build -j"$jobs"

if [ "$mode" = demo ]; then
  exec deploy/demo.sh build/odeatlas out/demo
fi

(cd build && ctest --output-on-failure -j"$jobs" --timeout 600)

# The CUDA backend must compile wherever nvcc exists; its GPU tests skip without a GPU.
[ -x /usr/local/cuda/bin/nvcc ] && export PATH=/usr/local/cuda/bin:$PATH
if command -v nvcc >/dev/null; then
  cmake -S . -B build-cuda -G Ninja -DCMAKE_BUILD_TYPE=Release -DODEATLAS_CUDA=ON -DCMAKE_CUDA_ARCHITECTURES=90
  cmake --build build-cuda -j"$jobs"
  (cd build-cuda && ctest --output-on-failure -j"$jobs" --timeout 600 -LE deploy)  # deployment: once is enough
else
  echo "setup.sh: nvcc not found; the CUDA backend was not compiled" >&2
fi
