"""Instantiate, step, save/serialize/restore and free the packaged FMU many
times through FMPy; run under valgrind by tests/abuse/valgrind_fmpy.sh, which
counts only the errors whose stack passes through the FMU's library."""

import sys

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave


def main(fmu, cycles):
    md = read_model_description(fmu)
    unzipped = extract(fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    for i in range(cycles):
        s = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName=f"c{i}")
        s.instantiate()
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
        t = 0.0
        for k in range(20):
            s.setReal([vr["u_d"], vr["H"]], [3e4 * k, 1e4 * k])
            s.doStep(t, 1e-3)
            t += 1e-3
        state = s.getFMUstate()
        blob = s.serializeFMUstate(state)
        restored = s.deSerializeFMUstate(blob)
        s.setFMUstate(restored)
        s.freeFMUstate(restored)
        s.freeFMUstate(state)
        s.getReal([vr["v"], vr["M"]])
        s.terminate()
        s.freeInstance()


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]))
