#!/usr/bin/env python3
"""An independent check of a reported worst fault: a wide search of the fault set through
FMPy and SciPy, none of fmusyn's code in the loop.

The fault set is read from a problem file with a [worst_case] section: the box of its
parameters, the [[linear_constraint]] rows over them and the [[l1_constraint]] budgets
(each row's L1 term is checked against the FMU output named by --l1-output, if given).
The design is the one of a result.json: its final design, or that of a worst-case
round (--round K). The search:

1. hit-and-run points of the set (its own sampler) and every box corner pulled back along
   its ray onto the boundary, each simulated once;
2. SLSQP maximizations of the problem's objective (exact gradients of the linear rows and
   the L1 budgets, forward differences of the FMU objective) from the best of them and
   from random ones, --starts in all;
3. a derivative-free polish of the best ends along the boundary.

It prints the degradation (--output, the fault index) at the reported worst fault and at
the worst found, and exits with 1 if the worst found is more than --tolerance above.

    .venv/bin/python scripts/worst-fault-check.py PROBLEM RESULT [--round K] [--starts N]
"""

import argparse
import csv
import json
import pathlib
import sys
import time
import tomllib

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from scipy.optimize import minimize


def fault_set(problem, base):
    """Box (lo, hi), linear rows (A, lower, upper) and budgets [(W, A1, U)] over the
    fault parameters, in the order of worst_case.parameters."""
    wc = problem["worst_case"]
    names = sorted(wc["parameters"])
    lo = np.array([wc["parameters"][n][0] for n in names])
    hi = np.array([wc["parameters"][n][1] for n in names])
    rows, lower, upper = [], [], []
    for spec in problem.get("linear_constraint", []):
        terms = spec["terms"]
        if not set(terms) <= set(names):
            continue
        count = max((len(v) for v in terms.values() if isinstance(v, list)), default=1)
        for k in range(count):
            row = [0.0] * len(names)
            for n, v in terms.items():
                row[names.index(n)] = v[k] if isinstance(v, list) else v
            rows.append(row)
            lower.append(spec.get("lower", -np.inf))
            upper.append(spec.get("upper", np.inf))
    budgets = []
    for spec in problem.get("l1_constraint", []):
        if "table" in spec:
            with open(base / spec["table"]) as f:
                table = list(csv.DictReader(f))
            weights = np.array([float(r["weight"]) for r in table])
            a1 = np.array([[float(r.get(n, 0.0)) for n in names] for r in table])
        else:
            terms = spec["terms"]
            count = max((len(v) for v in terms.values() if isinstance(v, list)), default=1)
            a1 = np.array([[(terms[n][k] if isinstance(terms[n], list) else terms[n]) if n in terms else 0.0
                            for n in names] for k in range(count)])
            weights = np.array(spec.get("weights", [1.0] * count))
        budgets.append((weights, a1, spec["upper"]))
    return names, lo, hi, np.array(rows).reshape(-1, len(names)), np.array(lower), np.array(upper), budgets


class FaultSet:
    def __init__(self, lo, hi, a, lower, upper, budgets):
        self.lo, self.hi, self.a, self.lower, self.upper, self.budgets = lo, hi, a, lower, upper, budgets

    def violation(self, x):
        v = max(np.max(self.lo - x), np.max(x - self.hi), 0.0)
        if len(self.a):
            ax = self.a @ x
            v = max(v, np.max(self.lower - ax), np.max(ax - self.upper))
        for w, a1, u in self.budgets:
            v = max(v, w @ np.abs(a1 @ x) - u)
        return v

    def contains(self, x):
        return self.violation(x) <= 0.0

    def reach(self, x, d):
        """The largest t with x + s d in the set for s in [0, t], x in the set."""
        t = np.inf
        for j in range(len(x)):
            if d[j] > 0:
                t = min(t, (self.hi[j] - x[j]) / d[j])
            elif d[j] < 0:
                t = min(t, (self.lo[j] - x[j]) / d[j])
        if len(self.a):
            ax, ad = self.a @ x, self.a @ d
            for v, s, l, u in zip(ax, ad, self.lower, self.upper):
                if s > 0:
                    t = min(t, (u - v) / s)
                elif s < 0:
                    t = min(t, (l - v) / s)
        lo, hi = 0.0, t
        if not self.contains(x + hi * d):
            for _ in range(200):
                mid = 0.5 * (lo + hi)
                if self.contains(x + mid * d):
                    lo = mid
                else:
                    hi = mid
            return lo
        return hi

    def pull_back(self, x):
        """x if it is in the set, else the boundary point on the ray from the origin."""
        if self.contains(x):
            return x
        return self.reach(np.zeros_like(x), x) * x

    def hit_and_run(self, count, thin, rng):
        x = np.zeros(len(self.lo))
        widths = self.hi - self.lo
        out = []
        for _ in range(count):
            for _ in range(thin):
                d = widths * rng.standard_normal(len(x))
                t_hi, t_lo = self.reach(x, d), -self.reach(x, -d)
                x = x + rng.uniform(t_lo, t_hi) * d
                if not self.contains(x):
                    x = self.pull_back(x)
            out.append(x.copy())
        return out


class Plant:
    """The FMU through FMPy, one instance reset between evaluations."""

    def __init__(self, path):
        self.md = read_model_description(path)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=extract(path),
                             modelIdentifier=self.md.coSimulation.modelIdentifier,
                             instanceName="check")
        self.fmu.instantiate()
        self.count = 0

    def outputs(self, values, names):
        f = self.fmu
        self.count += 1
        try:
            f.setupExperiment(startTime=0.0)
            f.setReal([self.vr[n] for n in values], list(values.values()))
            f.enterInitializationMode()
            f.exitInitializationMode()
            y = f.getReal([self.vr[n] for n in names])
            f.reset()
            return y
        except FMICallException:
            # The instance is unusable after an error: a fresh one for the next call.
            f.freeInstance()
            f.instantiate()
            raise


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("problem", type=pathlib.Path)
    ap.add_argument("result", type=pathlib.Path)
    ap.add_argument("--round", type=int, help="the design and worst fault of this worst-case round")
    ap.add_argument("--starts", type=int, default=400)
    ap.add_argument("--samples", type=int, default=3000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--output", default="degradation", help="the fault index output")
    ap.add_argument("--l1-output", help="an FMU output that must equal the L1 budget's sum")
    ap.add_argument("--tolerance", type=float, default=1e-3)
    a = ap.parse_args()

    problem = tomllib.loads(a.problem.read_text())
    base = a.problem.parent
    result = json.loads(a.result.read_text())
    names, lo, hi, rows, lower, upper, budgets = fault_set(problem, base)
    fs = FaultSet(lo, hi, rows, lower, upper, budgets)
    wc = result["worst_case"]
    if a.round is None:
        design, reported = result["design"], [wc["worst"][n] for n in names]
    else:
        r = wc["rounds"][a.round]
        design = dict(zip(sorted(result["design"]), r["design"]))
        reported = r["worst"]
    reported = np.array(reported)
    terms = problem["objective"]["output"]
    terms = {terms: 1.0} if isinstance(terms, str) else terms
    plant = Plant(base / problem["plant"]["fmu"])
    fixed = {k: float(v) for k, v in problem["plant"].get("start_values", {}).items()}
    fixed.update(design)
    watched = list(terms) + [a.output] + ([a.l1_output] if a.l1_output else [])

    def outputs(x):
        values = dict(fixed)
        values.update(zip(names, map(float, x)))
        return dict(zip(watched, plant.outputs(values, watched)))

    def gamma(x):
        y = outputs(x)
        return sum(w * y[n] for n, w in terms.items())

    started = time.time()
    rng = np.random.default_rng(a.seed)
    # The FMU's own L1 sum agrees with the budget rows at random points of the set.
    if a.l1_output:
        for x in fs.hit_and_run(20, 5, rng):
            w, a1, _ = budgets[0]
            mine, theirs = w @ np.abs(a1 @ x), outputs(x)[a.l1_output]
            assert abs(mine - theirs) <= 1e-12 * max(abs(theirs), 1e-300), (mine, theirs)

    d = len(names)
    corners = [np.where([(m >> j) & 1 for j in range(d)], hi, lo) for m in range(1 << d)]
    candidates = [fs.pull_back(c) for c in corners] + fs.hit_and_run(a.samples, 2 * d, rng)
    values = np.array([gamma(x) for x in candidates])
    order = list(np.argsort(-values))
    half = a.starts // 2
    picks = order[:half] + list(rng.choice(order[half:], size=min(a.starts - half, len(order) - half), replace=False))

    widths = hi - lo

    # SLSQP may step outside the set between iterates: there the objective is that of the
    # point pulled back onto the set (the plant may have no physical structure outside).
    def inside(x):
        return gamma(fs.pull_back(np.clip(x, lo, hi)))

    def negative(x):
        return -inside(x)

    def gradient(x):
        g0 = inside(x)
        g = np.zeros(d)
        for j in range(d):
            step = 1e-7 * widths[j]
            e = x.copy()
            e[j] += step
            g[j] = (inside(e) - g0) / step
        return -g

    constraints = []
    if len(rows):
        finite_u, finite_l = np.isfinite(upper), np.isfinite(lower)
        constraints.append({"type": "ineq", "fun": lambda x: upper[finite_u] - rows[finite_u] @ x,
                            "jac": lambda x: -rows[finite_u]})
        constraints.append({"type": "ineq", "fun": lambda x: rows[finite_l] @ x - lower[finite_l],
                            "jac": lambda x: rows[finite_l]})
    for w, a1, u in budgets:
        constraints.append({"type": "ineq",
                            "fun": lambda x, w=w, a1=a1, u=u: np.array([u - w @ np.abs(a1 @ x)]),
                            "jac": lambda x, w=w, a1=a1: -((w * np.sign(a1 @ x)) @ a1)[None, :]})
    ends, failed = [], 0
    for i in picks:
        x0 = candidates[i]
        try:
            r = minimize(negative, x0, jac=gradient, method="SLSQP", bounds=list(zip(lo, hi)),
                         constraints=constraints, options={"maxiter": 60, "ftol": 1e-14})
            x = fs.pull_back(np.clip(r.x, lo, hi))
        except (ValueError, ArithmeticError, FMICallException):
            failed += 1
            continue
        ends.append((gamma(x), x))
    ends.sort(key=lambda e: -e[0])

    # Derivative-free polish of the best ends: random moves, pulled back onto the set.
    polished = []
    for value, x in ends[:10]:
        step = 0.05
        for _ in range(150):
            trial = fs.pull_back(np.clip(x + step * widths * rng.standard_normal(d), lo, hi))
            v = gamma(trial)
            if v > value:
                value, x = v, trial
            else:
                step *= 0.97
        polished.append((value, x))
    best_value, best = max(polished + ends[:1] + [(values.max(), candidates[int(np.argmax(values))])],
                           key=lambda e: e[0])

    assert fs.violation(reported) <= 1e-12, f"the reported fault is outside the set by {fs.violation(reported)}"
    rep = outputs(reported)[a.output]
    found = outputs(best)[a.output]
    excess = (found - rep) / abs(rep)
    within = sum(1 for v, _ in ends if v >= best_value - 1e-3 * abs(best_value))
    print(f"{a.result}: {a.output} at the reported worst fault {rep:.6e}; "
          f"worst of {len(ends)} SLSQP starts from {len(candidates)} candidates "
          f"({within} within 0.1%, {failed} failed) {found:.6e}, {100 * excess:+.3f}%; "
          f"{plant.count} simulations, {time.time() - started:.0f} s")
    print("worst found:", {n: float(v) for n, v in zip(names, best)})
    sys.exit(1 if excess > a.tolerance else 0)


if __name__ == "__main__":
    main()
