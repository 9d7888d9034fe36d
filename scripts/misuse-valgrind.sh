#!/usr/bin/env bash
# Runs the misuse harness of our plant FMUs (tests/tests/misuse.rs) under valgrind's leak
# checker: it fails on any invalid read or write and on any definitely lost block.
# FMUSYN_MISUSE_SEQUENCES sets the call sequences per FMU (default here 40).
set -euo pipefail
cd "$(dirname "$0")/.."
command -v valgrind >/dev/null || { echo "scripts/misuse-valgrind.sh: install valgrind first" >&2; exit 1; }
bin=$(cargo test --release -p fmusyn-tests --test misuse --no-run --message-format=json 2>/dev/null |
    python3 -c 'import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("executable"):
        print(m["executable"])' | tail -n 1)
FMUSYN_MISUSE_SEQUENCES=${FMUSYN_MISUSE_SEQUENCES:-40} valgrind --quiet --leak-check=full \
    --show-leak-kinds=definite --errors-for-leak-kinds=definite --error-exitcode=1 \
    "$bin" --test-threads=1 --nocapture
