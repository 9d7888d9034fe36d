#!/usr/bin/env bash
# Builds every plant FMU and the fmusyn binary, then runs the bundled default problem:
# the tracking and decoupling design of the VLS launcher (seed 002, section 4.1) from its
# documented start, linear stage then nonlinear, with its report in out/launcher-design/;
# and the launcher in closed loop with the seed's controller (26), one-degree steps on
# theta, psi and phi, in out/launcher/step_<angle>.csv and out/launcher/steps.svg.
set -euo pipefail
cd "$(dirname "$0")/.."

cargo run --release --quiet -p fmu-pack
cargo build --release --quiet -p orchestrator --bin fmusyn
fmusyn=target/release/fmusyn
out=out/launcher
mkdir -p "$out"
one_degree=0.017453292519943295
for angle in theta psi phi; do
    "$fmusyn" simulate target/fmu/Launcher.fmu \
        --controller models/launcher/problems/controller26.toml \
        --reference theta=0 psi=0 phi=0 "$angle=$one_degree" \
        --stop-time 5 --step 0.01 \
        --output "$out/step_$angle.csv"
done
"$fmusyn" plot "$out/step_theta.csv" "$out/step_psi.csv" "$out/step_phi.csv" \
    --columns theta,psi,phi --scale 57.29577951308232 --y-label "angle (deg)" \
    --output "$out/steps.svg"
echo "wrote $out/step_theta.csv, $out/step_psi.csv, $out/step_phi.csv and $out/steps.svg"

"$fmusyn" design models/launcher/problems/tracking.toml --out out/launcher-design
"$fmusyn" check models/launcher/problems/tracking.toml --design out/launcher-design/result.json
echo "the design's report: out/launcher-design/report.html (open it in a browser)"
