"""Checked by mypy (python.mypy): the package's annotations and stubs carry a notebook's usual
calls without type errors. Not run."""
import numpy as np

import synergy


def example() -> float:
    motions: list[synergy.Motion] = synergy.load("reaching.csv", subjects=["P01"])
    speed: np.ndarray = motions[0].hand_speed()
    result: synergy.FitResult = synergy.fit(motions[0], model="SC", budget=100, threads=2)
    archive = synergy.Archive("out.h5")
    runs = archive.runs()
    chain: synergy.Chain = synergy.arm_chain(upper_arm=0.31)
    m = synergy.synthesize(chain, np.zeros(chain.dofs), [0.4, -0.2, 0.0], model="SB", frames=10)
    return result.distance + float(speed.max()) + float(len(runs)) + synergy.distance(m, motions[0])
