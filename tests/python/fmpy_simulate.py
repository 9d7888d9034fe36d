"""Simulate an FMU with FMPy and write the result with round-trip precision.

usage: fmpy_simulate.py FMU STOP STEP OUT.csv [--input IN.csv] [--fmi-type TYPE]
    [--relative-tolerance TOL] [name=value ...]

Start values are typed as written: true/false, whole numbers, real numbers, else text.
"""
import argparse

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
    with open(a.out, "w") as f:
        f.write(",".join('"%s"' % n for n in names) + "\n")
        for row in result:
            f.write(",".join(cell(v) for v in row) + "\n")


def cell(v):
    if isinstance(v, (bytes, str)):
        text = v.decode() if isinstance(v, bytes) else v
        return '"%s"' % text.replace('"', '""')
    return repr(float(v))


if __name__ == "__main__":
    main()
