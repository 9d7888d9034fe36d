"""Print an FMU's Jacobian of the state derivatives and the Real outputs over the states
and the Real inputs at its initial point, from FMPy's fmi2GetDirectionalDerivative
(Model Exchange), one known at a time, as JSON {"rows": [...], "columns": [...], "jacobian": [[...]]}.

usage: fmpy_jacobian.py FMU
"""
import json
import shutil
import sys

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Model


def main():
    path = sys.argv[1]
    md = read_model_description(path)
    if not md.modelExchange.providesDirectionalDerivative:
        sys.exit(f"{path}: providesDirectionalDerivative is false")
    unzipped = extract(path)
    try:
        fmu = FMU2Model(
            guid=md.guid,
            unzipDirectory=unzipped,
            modelIdentifier=md.modelExchange.modelIdentifier,
            instanceName="jacobian",
        )
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        fmu.enterContinuousTimeMode()
        states = [d.variable.derivative for d in md.derivatives]
        derivatives = [d.variable for d in md.derivatives]
        outputs = [o.variable for o in md.outputs if o.variable.type == "Real"]
        inputs = [v for v in md.modelVariables if v.causality == "input" and v.type == "Real"]
        unknowns = [v.valueReference for v in derivatives + outputs]
        columns = states + inputs
        jacobian = [
            list(fmu.getDirectionalDerivative(unknowns, [v.valueReference], [1.0]))
            for v in columns
        ]
        fmu.terminate()
        fmu.freeInstance()
    finally:
        shutil.rmtree(unzipped, ignore_errors=True)
    print(json.dumps({
        "rows": [v.name for v in derivatives + outputs],
        "columns": [v.name for v in columns],
        "jacobian": [[row[i] for row in jacobian] for i in range(len(unknowns))],
    }))


if __name__ == "__main__":
    main()
