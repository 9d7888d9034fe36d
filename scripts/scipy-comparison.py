#!/usr/bin/env python3
"""fmusyn against FMPy + SciPy on the tutorial's tank design, side by side in one run.

The problem is examples/tank/level.toml: the PI gains (ki, kx) of the pump command
u = ki * integral(1 - h) + kx * h, sampled and held every 0.1 s over 40 s, such that the
level h stays below 1.05 m, is above 0.95 m from 15 s on, and u stays below 1. The SciPy
side is what one writes by hand: FMPy's FMU2Slave in a Python loop for the closed loop (the
same sample and hold as fmusyn), every envelope sample a constraint of SLSQP (objective 0:
find a feasible design), forward differences. Both start from the file's gains. Prints
the wall time, the simulations and whether the end meets every constraint, best of three.

    .venv/bin/python scripts/scipy-comparison.py     (needs: pip install fmpy scipy)

Builds examples/tank/Tank.fmu and uses target/release/fmusyn (or $FMUSYN).
"""

import json
import os
import pathlib
import subprocess
import tempfile
import time

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from scipy.optimize import minimize

ROOT = pathlib.Path(__file__).resolve().parent.parent
FMUSYN = pathlib.Path(os.environ.get("FMUSYN", ROOT / "target/release/fmusyn"))
STEP, STOP = 0.1, 40.0
START = (0.05, -0.2)


class Loop:
    """The closed loop through FMPy: one instance, reset between simulations."""

    def __init__(self, fmu):
        md = read_model_description(fmu)
        vr = {v.name: v.valueReference for v in md.modelVariables}
        self.u, self.h = vr["u"], vr["h"]
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(fmu),
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName="loop")
        self.fmu.instantiate()
        self.simulations = 0

    def run(self, gains):
        ki, kx = gains
        f = self.fmu
        f.setupExperiment(startTime=0.0)
        f.enterInitializationMode()
        f.exitInitializationMode()
        n = int(round(STOP / STEP))
        integral, t, hs, us = 0.0, 0.0, [], []
        for k in range(n + 1):
            h = f.getReal([self.h])[0]
            u = ki * integral + kx * h
            hs.append(h)
            us.append(u)
            if k == n:
                break
            f.setReal([self.u], [u])
            f.doStep(currentCommunicationPoint=t, communicationStepSize=STEP)
            t = (k + 1) * STEP
            integral += STEP * (1.0 - h)
        f.reset()
        self.simulations += 1
        return np.array(hs), np.array(us)


def margins(loop, gains):
    """Every envelope sample as a constraint value >= 0."""
    h, u = loop.run(gains)
    t = np.arange(len(h)) * STEP
    return np.concatenate([1.05 - h, (h - 0.95)[t >= 15.0 - 1e-9], 1.0 - u])


def scipy_design(fmu):
    loop = Loop(fmu)
    started = time.perf_counter()
    r = minimize(lambda g: 0.0, np.array(START), jac=lambda g: np.zeros(2), method="SLSQP",
                 constraints=[{"type": "ineq", "fun": lambda g: margins(loop, g)}],
                 options={"maxiter": 100, "ftol": 1e-10})
    wall = time.perf_counter() - started
    worst = max(0.0, -margins(loop, r.x).min())
    return wall, loop.simulations, worst, r.x


def fmusyn_design(problem, out):
    started = time.perf_counter()
    subprocess.run([FMUSYN, "design", problem, "--out", out, "--quiet"], check=True)
    wall = time.perf_counter() - started
    r = json.loads((out / "result.json").read_text())
    return wall, r["simulations"], r["max_violation"], list(r["design"].values())


def main():
    subprocess.run([ROOT / "examples/tank/build.sh"], check=True, stdout=subprocess.DEVNULL)
    fmu = ROOT / "examples/tank/Tank.fmu"
    problem = ROOT / "examples/tank/level.toml"
    with tempfile.TemporaryDirectory() as tmp:
        ours = min((fmusyn_design(problem, pathlib.Path(tmp) / f"run{k}") for k in range(3)),
                   key=lambda r: r[0])
    theirs = min((scipy_design(fmu) for _ in range(3)), key=lambda r: r[0])
    print("| | wall (s) | simulations | largest violation at the end | gains (ki, kx) |")
    print("|---|---|---|---|---|")
    for name, (wall, sims, worst, gains) in [("fmusyn design", ours), ("FMPy + SciPy SLSQP", theirs)]:
        print(f"| {name} | {wall:.3f} | {sims} | {worst:.2e} | {gains[0]:.4f}, {gains[1]:.4f} |")
    print(f"\nFMPy + SciPy takes {theirs[0] / ours[0]:.1f} times fmusyn's wall time "
          f"(fmusyn's includes starting its process and unpacking the FMU).")


if __name__ == "__main__":
    main()
