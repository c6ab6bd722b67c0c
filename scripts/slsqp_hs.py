#!/usr/bin/env python3
"""Iteration counts of SciPy's SLSQP on flexdyn's optimizer test problems.

Not part of CI. The problems mirror src/optimize/test_problems.rs (Hock &
Schittkowski 1981 statements and start points), with analytic gradients as
flexdyn's solver gets. Run in a throwaway venv:

    python3 -m venv /tmp/venv-optim && /tmp/venv-optim/bin/pip install scipy
    /tmp/venv-optim/bin/python scripts/slsqp_hs.py
"""
import numpy as np
from scipy.optimize import minimize

INF = np.inf


def ineq_lower(c, dc, lo):  # c(x) >= lo  ->  SLSQP 'ineq' fun >= 0
    return {"type": "ineq", "fun": lambda x: c(x) - lo, "jac": dc}


def ineq_upper(c, dc, up):  # c(x) <= up
    return {"type": "ineq", "fun": lambda x: up - c(x), "jac": lambda x: -np.asarray(dc(x))}


def eq(c, dc, v):
    return {"type": "eq", "fun": lambda x: c(x) - v, "jac": dc}


def rosen(a, b):
    return 100 * (b - a * a) ** 2 + (1 - a) ** 2


PROBLEMS = [
    ("HS6", lambda x: (1 - x[0]) ** 2, lambda x: [-2 * (1 - x[0]), 0.0],
     [eq(lambda x: 10 * (x[1] - x[0] ** 2), lambda x: [-20 * x[0], 10.0], 0.0)],
     None, [-1.2, 1.0], [1.0, 1.0]),
    ("HS7", lambda x: np.log(1 + x[0] ** 2) - x[1],
     lambda x: [2 * x[0] / (1 + x[0] ** 2), -1.0],
     [eq(lambda x: (1 + x[0] ** 2) ** 2 + x[1] ** 2 - 4,
         lambda x: [4 * x[0] * (1 + x[0] ** 2), 2 * x[1]], 0.0)],
     None, [2.0, 2.0], [0.0, np.sqrt(3)]),
    ("HS21", lambda x: 0.01 * x[0] ** 2 + x[1] ** 2 - 100, lambda x: [0.02 * x[0], 2 * x[1]],
     [ineq_lower(lambda x: 10 * x[0] - x[1] - 10, lambda x: [10.0, -1.0], 0.0)],
     [(2, 50), (-50, 50)], [-1.0, -1.0], [2.0, 0.0]),
    ("HS35", lambda x: 9 - 8 * x[0] - 6 * x[1] - 4 * x[2] + 2 * x[0] ** 2 + 2 * x[1] ** 2
     + x[2] ** 2 + 2 * x[0] * x[1] + 2 * x[0] * x[2],
     lambda x: [-8 + 4 * x[0] + 2 * x[1] + 2 * x[2], -6 + 4 * x[1] + 2 * x[0], -4 + 2 * x[2] + 2 * x[0]],
     [ineq_lower(lambda x: 3 - x[0] - x[1] - 2 * x[2], lambda x: [-1.0, -1.0, -2.0], 0.0)],
     [(0, None)] * 3, [0.5] * 3, [4 / 3, 7 / 9, 4 / 9]),
    ("HS71", lambda x: x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2],
     lambda x: [x[3] * (2 * x[0] + x[1] + x[2]), x[0] * x[3], x[0] * x[3] + 1, x[0] * (x[0] + x[1] + x[2])],
     [ineq_lower(lambda x: x[0] * x[1] * x[2] * x[3] - 25,
                 lambda x: [x[1] * x[2] * x[3], x[0] * x[2] * x[3], x[0] * x[1] * x[3], x[0] * x[1] * x[2]], 0.0),
      eq(lambda x: np.dot(x, x) - 40, lambda x: 2 * np.asarray(x), 0.0)],
     [(1, 5)] * 4, [1.0, 5.0, 5.0, 1.0], [1.0, 4.74299963, 3.82114998, 1.37940829]),
    ("HS76", lambda x: x[0] ** 2 + 0.5 * x[1] ** 2 + x[2] ** 2 + 0.5 * x[3] ** 2 - x[0] * x[2]
     + x[2] * x[3] - x[0] - 3 * x[1] + x[2] - x[3],
     lambda x: [2 * x[0] - x[2] - 1, x[1] - 3, 2 * x[2] - x[0] + x[3] + 1, x[3] + x[2] - 1],
     [ineq_lower(lambda x: 5 - x[0] - 2 * x[1] - x[2] - x[3], lambda x: [-1.0, -2.0, -1.0, -1.0], 0.0),
      ineq_lower(lambda x: 4 - 3 * x[0] - x[1] - 2 * x[2] + x[3], lambda x: [-3.0, -1.0, -2.0, 1.0], 0.0),
      ineq_lower(lambda x: x[1] + 4 * x[2] - 1.5, lambda x: [0.0, 1.0, 4.0, 0.0], 0.0)],
     [(0, None)] * 4, [0.5] * 4, [3 / 11, 23 / 11, 0.0, 6 / 11]),
    ("Rosenbrock on the unit disk", lambda x: rosen(x[0], x[1]),
     lambda x: [-400 * x[0] * (x[1] - x[0] ** 2) - 2 * (1 - x[0]), 200 * (x[1] - x[0] ** 2)],
     [ineq_upper(lambda x: x[0] ** 2 + x[1] ** 2, lambda x: [2 * x[0], 2 * x[1]], 1.0)],
     None, [-1.2, 1.0], [0.78641515, 0.61769831]),
    ("degenerate (LICQ fails)", lambda x: (x[0] - 2) ** 2 + (x[1] - 1) ** 2,
     lambda x: [2 * (x[0] - 2), 2 * (x[1] - 1)],
     [ineq_upper(lambda x: x[0] ** 2 - x[1], lambda x: [2 * x[0], -1.0], 0.0),
      ineq_upper(lambda x: x[0] + x[1], lambda x: [1.0, 1.0], 2.0),
      ineq_upper(lambda x: 2 * x[0] + 2 * x[1], lambda x: [2.0, 2.0], 4.0)],
     [(None, 1), (None, None)], [-1.0, 3.0], [1.0, 1.0]),
    ("infeasible", lambda x: x[0] + x[1], lambda x: [1.0, 1.0],
     [ineq_upper(lambda x: x[0] ** 2 + x[1] ** 2, lambda x: [2 * x[0], 2 * x[1]], 1.0),
      ineq_lower(lambda x: x[0] + x[1], lambda x: [1.0, 1.0], 3.0)],
     None, [2.0, 0.0], None),
]


def main():
    for ftol in (1e-6, 1e-10):  # SciPy's default, and tight enough for 1e-6 in x
        print(f"ftol = {ftol:g}")
        print("| problem | SLSQP nit | nfev + njev | status | max abs x error |")
        for name, f, g, cons, bounds, x0, xopt in PROBLEMS:
            r = minimize(f, np.asarray(x0, float), jac=lambda x, g=g: np.asarray(g(x), float),
                         method="SLSQP", bounds=bounds, constraints=cons,
                         options={"ftol": ftol, "maxiter": 200})
            err = "-" if xopt is None else f"{np.max(np.abs(r.x - np.asarray(xopt))):.1e}"
            print(f"| {name} | {r.nit} | {r.nfev} + {r.njev} | {r.status}: {r.message} | {err} |")


if __name__ == "__main__":
    main()
