"""The mAEWing2 flutter-margin problem of the optimizer issue, solved with
SciPy SLSQP on flexdyn's exact Jacobian (shared by the SciPy and OpenMDAO
tests):

    minimize   (f1/f1_0 - 1)^2 + (Iyy/Iyy_0 - 1)^2
    subject to flutter.speed >= 80 kt (in the file's ft/s) over 30kt..150kt
               short_period.zeta >= 0.35

with f1 = modes[0].frequency_hz, Iyy = mass.iyy, variables scaled by their
nominal values.
"""

from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize

import flexdyn

PARAMS = ["modes[0].frequency_hz", "mass.iyy"]
OUTPUTS = ["flutter.speed", "short_period.zeta"]
RANGE = "30kt..150kt"
VF_MIN = 80 * 1.68781  # ft/s, as the optimizer issue states it
ZETA_MIN = 0.35


@dataclass
class Solution:
    x_phys: np.ndarray
    objective: float
    values: np.ndarray
    iterations: int
    evaluations: int
    multipliers: np.ndarray


def solve_scipy(path: str, exact: bool = True) -> Solution:
    ac = flexdyn.Aircraft.load(path)
    x0 = ac.values(PARAMS)
    cache = {}
    count = [0]

    def ev(z):
        key = tuple(np.asarray(z, dtype=float))
        if key not in cache:
            count[0] += 1
            v, jac = ac.evaluate(OUTPUTS, wrt=PARAMS, set=dict(zip(PARAMS, x0 * z)), range=RANGE)
            cache[key] = (v, jac * x0)  # d/dz, z = x / x0
        return cache[key]

    cons = [
        {"type": "ineq", "fun": lambda z: ev(z)[0][0] / VF_MIN - 1},
        {"type": "ineq", "fun": lambda z: ev(z)[0][1] - ZETA_MIN},
    ]
    if exact:
        cons[0]["jac"] = lambda z: ev(z)[1][0] / VF_MIN
        cons[1]["jac"] = lambda z: ev(z)[1][1]
    r = minimize(
        lambda z: float(np.sum((z - 1) ** 2)),
        np.ones(2),
        jac=lambda z: 2 * (z - 1),
        constraints=cons,
        method="SLSQP",
        bounds=[(0.5, 2.0), (0.5, 2.0)],
        options={"ftol": 1e-12, "maxiter": 100},
    )
    assert r.success, r.message
    return Solution(x0 * r.x, float(r.fun), ev(r.x)[0], int(r.nit), count[0], np.asarray(r.multipliers if hasattr(r, "multipliers") else []))
