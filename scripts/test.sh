#!/usr/bin/env bash
# Runs every test of the workspace. Installs what the tests need when it is missing:
# FMPy and pythonfmu in .venv (conformance tests, a Python-exported FMU), libclang
# (bindgen, for the rust-fmi importer and the MPI bindings), Open MPI (the --mpi tests)
# and Chromium (the HTML report, in a real browser).
set -euo pipefail
cd "$(dirname "$0")/.."

if ! ldconfig -p | grep -q 'libclang\(-[0-9.]*\)\?\.so '; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
        apt-get update -qq
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libclang-dev >/dev/null
    else
        echo "scripts/test.sh: libclang is missing; install libclang-dev (needed by the rust-fmi test importer)" >&2
        exit 1
    fi
fi
if ! command -v mpirun >/dev/null || ! ldconfig -p | grep -q 'libmpi\.so '; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
        apt-get update -qq
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libopenmpi-dev openmpi-bin >/dev/null
    else
        echo "scripts/test.sh: Open MPI is missing; install libopenmpi-dev and openmpi-bin (the --mpi tests run under mpirun)" >&2
        exit 1
    fi
fi
if ! command -v chromium >/dev/null; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
        apt-get update -qq
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
    else
        echo "scripts/test.sh: chromium is missing; install it (the HTML report test opens report.html in it)" >&2
        exit 1
    fi
fi
if ! .venv/bin/python -c "import fmpy, pythonfmu" 2>/dev/null; then
    python3 -m venv .venv
    .venv/bin/pip install --quiet fmpy pythonfmu
fi
export FMUSYN_PYTHON="$PWD/.venv/bin/python"

cargo test --workspace --release
