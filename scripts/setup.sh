#!/usr/bin/env bash
# Installs the Debian 12 (bookworm) packages metachron builds and runs with; --tests adds what
# only the tests use, --fuzz what the fuzzers use. Idempotent: installs only the missing ones.
# Uses sudo when not root. Keep the base list in lockstep with the Dockerfile (which runs this).
#   scripts/setup.sh            the build, the main job (its --plot), the daemon, the Python client
#   scripts/setup.sh --tests    + PostgreSQL (the pool's tests start a throwaway server), VTK (the
#                               .vtu test), nbconvert/ipykernel (the notebook test), optuna and
#                               friends (metachron optimize), openssl (throwaway TLS certificates)
#   scripts/setup.sh --fuzz     + clang and its OpenMP runtime (scripts/fuzz.sh)
set -euo pipefail

PACKAGES=(
  build-essential cmake g++
  libeigen3-dev libspdlog-dev libgtest-dev libgmock-dev
  libprotobuf-dev protobuf-compiler libgrpc++-dev protobuf-compiler-grpc
  libsqlite3-dev libssl-dev  # libssl: the pool auth record's PBKDF2 (server/pool_auth.cpp)
  libpq-dev                  # the pool's job store client (the server itself comes with --tests)
  python3 python3-grpcio python3-protobuf python3-numpy python3-matplotlib
  python3-venv               # pip install ./clients/python into a venv (clients/python/README.md)
)
TEST_PACKAGES=(
  postgresql-15  # the pool's shared job store; its tests start a throwaway server
  python3-yaml   # tests/python/test_deploy.py reads deploy/'s files
  python3-optuna python3-psycopg2 python3-sklearn  # metachron optimize (optimize.py): its study
                                                   # in a pool's PostgreSQL, parameter importance
  python3-nbconvert python3-ipykernel  # the notebook test runs examples/first_notebook.ipynb
  python3-pandas  # Job.dataframe() (clients/python/metachron/jobs.py)
  openssl         # the service tests make throwaway TLS certificates
  python3-vtk9    # the VTK test reads metachron's .vtu files with VTK's own reader
)
for arg in "$@"; do
  case "$arg" in
    --tests) PACKAGES+=("${TEST_PACKAGES[@]}") ;;
    --fuzz) PACKAGES+=(clang libomp-14-dev) ;;  # libFuzzer and the sanitizers come with clang
    *) echo "setup.sh: unknown option $arg (allowed: --tests, --fuzz)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ "${#missing[@]}" -eq 0 ]; then
  echo "setup.sh: all ${#PACKAGES[@]} packages are installed"
  exit 0
fi

if [ "$(id -u)" -eq 0 ]; then
  SUDO=()
elif command -v sudo >/dev/null 2>&1; then
  SUDO=(sudo)
else
  echo "setup.sh: missing packages (${missing[*]}) and neither root nor sudo" >&2
  exit 1
fi

echo "setup.sh: installing ${missing[*]}"
"${SUDO[@]}" apt-get update
"${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive \
  apt-get install -y --no-install-recommends "${missing[@]}"
