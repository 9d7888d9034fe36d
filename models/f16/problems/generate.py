"""Writes design.toml and verify.toml of the reliable F-16 design beside this script:
the six operational modes of seed 002's Table 1 (and, for verify.toml, the 25% and 50%
stabilator impairments), three unit steps in each, and the same envelopes everywhere.

usage: python3 models/f16/problems/generate.py
"""
import os
import sys


def problem(verify):
    modes = [
        ("nominal", {}),
        ("stab_right_failed", {"eff_stab_right": 0.0}),
        ("stab_left_failed", {"eff_stab_left": 0.0}),
        ("ail_right_failed", {"eff_ail_right": 0.0}),
        ("ail_left_failed", {"eff_ail_left": 0.0}),
        ("stab_75_impaired", {"eff_stab_right": 0.25, "eff_stab_left": 0.25}),
    ]
    if verify:
        modes += [("stab_25_impaired", {"eff_stab_right": 0.75, "eff_stab_left": 0.75}),
                  ("stab_50_impaired", {"eff_stab_right": 0.5, "eff_stab_left": 0.5})]
    z = ["mu_dot", "dalpha", "dbeta"]
    short = {"mu_dot": "roll", "dalpha": "alpha", "dbeta": "beta"}
    out = []
    w = out.append
    if verify:
        w("""# Verification of a reliable F-16 design (design.toml) on the nonlinear FMU: the 18
# scenarios of design.toml simulated on the F16 FMU itself instead of its linearizations,
# plus the 25% and 50% stabilator impairments that the design did not see (24 scenarios),
# and the spectral abscissa of all eight linearized closed loops. Run after a design:
#
#     fmusyn check models/f16/problems/verify.toml --design out/f16-design/result.json
#
# Written by generate.py beside this file, with the envelopes of design.toml. Here only
# heading, position, altitude and bank are frozen in the linearizations: the closed loops
# keep the pitch attitude (phugoid) and the engine. Bank is left out because the integral
# of the mu_dot error and the bank angle are tied (int mu_dot = cos(alpha) phi in the
# linearization at wings-level trim), a neutral mode no feedback can move. The gust norm is
# reported here as a soft constraint of the design's bound.
    """)
    else:
        w("""# Reliable tracking design for the F-16 at high angle of attack (seed 002, section 4.2),
# on the linearizations of the Stevens & Lewis F-16 FMU in the six operational modes of the
# seed's Table 1. Written by generate.py beside this file. Run from the workspace root
# after `cargo run --release -p fmu-pack`:
#
#     fmusyn design models/f16/problems/design.toml --out out/f16-design
#     fmusyn check models/f16/problems/verify.toml --design out/f16-design/result.json
#
# Flight condition: the FMU's default trim, 250 ft/s at 10,000 ft, xcg 0.35 (alpha 17 deg).
# Controller of the seed's Fig. 4: u = Ki int(r - z) + Kx y with z = (mu_dot deg/s,
# alpha deg, beta deg) as increments from trim and y = (u, w, q, v, p, r) perturbations
# (ft/s and deg/s); u = the five surface increments (deg).
# Design model: the seed's (Liao et al. 2002) six states u, w, q, v, p, r, i.e. the FMU's
# linearization with bank, pitch attitude, heading, position, altitude and engine power
# frozen at trim (their rows and columns left out): the short-term dynamics, without the
# phugoid and spiral.
# Scenarios: a unit step on each reference (1 deg/s on mu_dot, 1 deg on alpha, 1 deg on
# beta) in each mode, 18 in all. The seed's envelopes are in its Figures 10 to 12, which are
# not in the text; these are chosen here, all soft:
# - nominal mode: the stepped channel within [-0.05, 1.1], at least 0.6 by 1 s and 0.9 by
#   1.5 s, within [0.97, 1.03] from 2.5 s; the other two channels within +-0.05;
# - failure modes (limited degradation allowed): within [-0.1, 1.2], at least 0.5 by 1 s
#   and 0.85 by 2 s, within [0.95, 1.05] from 3 s; the other two within +-0.1.
# Hard constraints: closed-loop spectral abscissa <= -0.01 1/s in all six modes, and the
# H2 norm from unit white noise through the Dryden filter
# G_w(s) = 2.5046 (s + 0.1517)/(s + 0.2628)^2 (5 m/s RMS; times 3.2808 for ft/s) to z in
# the nominal mode at most 0.15 (the start has 1.59). |Ki(k,l)| <= 15 (the seed's
# control-rate limit).
    """)

    w("[plant]")
    w('fmu = "../../../target/fmu/F16.fmu"')
    if verify:
        w('frozen_states = ["phi", "psi", "north", "east", "altitude"]')
    else:
        w('frozen_states = ["phi", "theta", "psi", "north", "east", "altitude", "power"]')
    w("")
    w("[plant.variants]")
    for m, v in modes[1:]:
        w('%s = { %s }' % (m, ", ".join("%s = %s" % kv for kv in v.items())))
    w("")
    w("[controller]")
    w('controls = ["d_stab_right", "d_stab_left", "d_ail_right", "d_ail_left", "d_rudder"]')
    w('regulated = ["mu_dot", "dalpha", "dbeta"]')
    w('measured = ["du", "dw", "dq", "dv", "dp", "dr"]')
    if verify:
        w("# The gains come from the design's result.json (fmusyn check --design).")
    else:
        w("# Documented start: three decoupled loops with the signs of the surfaces (a negative")
        w("# stabilator raises the nose; a negative right and positive left aileron roll right; a")
        w("# positive rudder increases beta), pitch, roll and yaw damping; no cross-coupling.")
    w("ki = [")
    w("    [0.0, -0.5, 0.0],")
    w("    [0.0, -0.5, 0.0],")
    w("    [-0.5, 0.0, 0.0],")
    w("    [0.5, 0.0, 0.0],")
    w("    [0.0, 0.0, 0.5],")
    w("]")
    w("kx = [")
    w("    [0.0, 0.0, 1.0, 0.0, 0.0, 0.0],")
    w("    [0.0, 0.0, 1.0, 0.0, 0.0, 0.0],")
    w("    [0.0, 0.0, 0.0, 0.0, 0.4, 0.0],")
    w("    [0.0, 0.0, 0.0, 0.0, -0.4, 0.0],")
    w("    [0.0, 0.0, 0.0, 0.0, 0.0, 2.0],")
    w("]")
    w("")
    w("[controller.bounds]")
    for k in range(1, 6):
        for l in range(1, 4):
            w('"ki[%d,%d]" = [-15.0, 15.0]' % (k, l))
    amp = {"mu_dot": 1.0, "dalpha": 1.0, "dbeta": 1.0}
    for m, _ in modes:
        for zi in z:
            w("")
            w("[[scenario]]")
            w('name = "%s-%s"' % (m, short[zi]))
            if m != "nominal":
                w('variant = "%s"' % m)
            w("stop_time = 6.0")
            w("step = 0.02" if not verify else "step = 0.01")
            w('references = { %s = { kind = "step", amplitude = 1.0 } }' % zi)
            for zj in z:
                w("")
                w("[[scenario.envelope]]")
                w('signal = "%s"' % zj)
                nominal = m == "nominal"
                if zj == zi:
                    if nominal:
                        w("upper = [[0.0, 1.1], [2.5, 1.03]]")
                        w("lower = [[0.0, -0.05], [1.0, 0.6], [1.5, 0.9], [2.5, 0.97]]")
                    else:
                        w("upper = [[0.0, 1.2], [3.0, 1.05]]")
                        w("lower = [[0.0, -0.1], [1.0, 0.5], [2.0, 0.85], [3.0, 0.95]]")
                else:
                    d = 0.05 if nominal else 0.1
                    w("upper = [[0.0, %s]]" % d)
                    w("lower = [[0.0, -%s]]" % d)
    w("")
    w("[[abscissa]]")
    w('name = "stability"')
    w("variants = [%s]" % ", ".join('"%s"' % m for m, _ in modes))
    w("bound = %s" % ("0.0" if verify else "-0.01"))
    w("hard = true")
    w("")
    w("[[h2]]")
    w('name = "gust"')
    w('from = ["w_gust"]')
    w('to = ["mu_dot", "dalpha", "dbeta"]')
    w("filter = { num = [8.2172, 1.24655], den = [1.0, 0.5256, 0.06906384] }")
    w("bound = 0.15")
    w("hard = %s" % ("false" if verify else "true"))
    if not verify:
        w("")
        w("[options]")
        w('stages = ["linear"]')
        w("max_iterations = 1000")
    return "\n".join(out) + "\n"


if __name__ == "__main__":
    here = os.path.dirname(os.path.abspath(__file__))
    out = sys.argv[1] if len(sys.argv) > 1 else here
    for name, verify in [("design.toml", False), ("verify.toml", True)]:
        with open(os.path.join(out, name), "w") as f:
            f.write(problem(verify))
