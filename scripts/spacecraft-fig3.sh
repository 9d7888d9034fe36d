#!/usr/bin/env bash
# Seed 000, Fig. 3: designs of uniform flange depth from 2.5 to 9 cm, each with a uniform
# flange depth error of -0.4 cm (delta = -0.2 cm on the half depth h), through the
# Spacecraft FMU: the time-optimal maneuver time of the design and the performance
# degradation bound (17) of the faulty structure. Prints a table (Markdown).
#
#     ./scripts/spacecraft-fig3.sh [SECTION]    (the cross-section reading, 1 to 3; default 1)
set -euo pipefail
cd "$(dirname "$0")/.."
section=${1:-1}
cargo build --release --quiet -p orchestrator --bin fmusyn
cargo run --release --quiet -p fmu-pack >/dev/null
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
echo "| flange depth (cm) | maneuver time (s) | degradation (rad) |"
echo "|---|---|---|"
for depth in 2.5 3 3.5 4 4.5 5 5.5 6 6.5 7 7.5 8 8.5 9; do
    h=$(awk -v d="$depth" 'BEGIN { printf "%.6f", d / 200 }')
    target/release/fmusyn simulate target/fmu/Spacecraft.fmu --stop-time 0.01 --step 0.01 \
        --output "$out/r.csv" --start-values "xi1=$h" "delta1=-0.002" "section=$section" >/dev/null
    awk -F, -v d="$depth" 'NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i }
        NR == 2 { printf "| %s | %.4f | %.4f |\n", d, $col["\"maneuver_time\""], $col["\"degradation\""] }' "$out/r.csv"
done
