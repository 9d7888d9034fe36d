"""Simulate an FMU with FMPy and write the result with round-trip precision.

usage: fmpy_simulate.py FMU STOP STEP OUT.csv [--input IN.csv] [--fmi-type TYPE]
    [--relative-tolerance TOL] [name=value ...]

Start values are typed as written: true/false, whole numbers, real numbers, else text.
An array variable (FMI 3.0) is written as one column per element, x[1], x[2], ... (x[1,2]
with more dimensions, row-major), as fmusyn names them.
"""
import argparse

import numpy as np

from fmpy import simulate_fmu
from fmpy.util import read_csv


def typed(text):
    if text in ("true", "false"):
        return text == "true"
    for convert in (int, float):
        try:
            return convert(text)
        except ValueError:
            pass
    return text


def main():
    p = argparse.ArgumentParser()
    p.add_argument("fmu")
    p.add_argument("stop", type=float)
    p.add_argument("step", type=float)
    p.add_argument("out")
    p.add_argument("--input")
    p.add_argument("--fmi-type", default="CoSimulation")
    p.add_argument("--relative-tolerance", type=float)
    p.add_argument("start", nargs="*")
    a = p.parse_intermixed_args()
    start = {k: typed(v) for k, v in (s.split("=", 1) for s in a.start)}
    result = simulate_fmu(
        a.fmu,
        stop_time=a.stop,
        output_interval=a.step,
        step_size=a.step,
        start_values=start,
        input=read_csv(a.input) if a.input else None,
        fmi_type=a.fmi_type,
        relative_tolerance=a.relative_tolerance,
    )
    names = result.dtype.names
    header = []
    for n in names:
        shape = result.dtype[n].shape
        if shape:
            header += ["%s[%s]" % (n, ",".join(str(i + 1) for i in k)) for k in np.ndindex(*shape)]
        else:
            header.append(n)
    with open(a.out, "w") as f:
        f.write(",".join('"%s"' % n for n in header) + "\n")
        for row in result:
            cells = []
            for v in row:
                values = np.asarray(v).reshape(-1) if np.ndim(v) else [v]
                cells += [cell(x) for x in values]
            f.write(",".join(cells) + "\n")


def cell(v):
    if isinstance(v, (bytes, str)):
        text = v.decode() if isinstance(v, bytes) else v
        return '"%s"' % text.replace('"', '""')
    return repr(float(v))


if __name__ == "__main__":
    main()
