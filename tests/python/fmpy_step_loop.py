"""Steps an FMU with FMPy's FMU2Slave (doStep + getReal of every output each step) and
prints the communication steps per second.

usage: fmpy_step_loop.py FMU STEPS STEP name=value ...
"""
import sys
import time

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave


def main():
    path, steps, h = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
    start = {k: float(v) for k, v in (s.split("=", 1) for s in sys.argv[4:])}
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    outputs = [v.valueReference for v in md.modelVariables if v.causality == "output"]
    unzipped = extract(path)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bench")
    fmu.instantiate()
    best = float("inf")
    for _ in range(3):
        fmu.reset()
        fmu.setReal([vr[k] for k in start], list(start.values()))
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        t0 = time.perf_counter()
        t = 0.0
        for k in range(steps):
            nxt = (k + 1) * h
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=nxt - t)
            fmu.getReal(outputs)
            t = nxt
        best = min(best, time.perf_counter() - t0)
    fmu.terminate()
    fmu.freeInstance()
    print(steps / best)


if __name__ == "__main__":
    main()
