#!/usr/bin/env bash
# Builds examples/tank/Tank.fmu from tank.c and modelDescription.xml: a C compiler makes
# the library, Python's zipfile packs it (no fmusyn code involved).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/binaries/linux64"
"${CC:-cc}" -shared -fPIC -O2 -fvisibility=hidden -Wall -Werror -I "$here/../../tests/c" \
    -o "$work/binaries/linux64/tank.so" "$here/tank.c" -lm
cp "$here/modelDescription.xml" "$work/"
rm -f "$here/Tank.fmu"
(cd "$work" && python3 -m zipfile -c "$here/Tank.fmu" modelDescription.xml binaries)
echo "examples/tank/Tank.fmu"
