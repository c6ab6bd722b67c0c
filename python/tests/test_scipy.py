"""SciPy minimize (SLSQP) with jac= from flexdyn on the mAEWing2
flutter-margin problem (flutter_margin.py), checked against the KKT
conditions and against the same problem solved with finite-difference
gradients."""

import numpy as np

import flexdyn
import flutter_margin as fm


def test_slsqp_with_exact_jacobian_solves_the_flutter_margin_problem(maewing2):
    s = fm.solve_scipy(maewing2)
    print(
        f"SciPy SLSQP optimum: f1 = {s.x_phys[0]:.6f} Hz, iyy = {s.x_phys[1]:.6f} slug ft^2, "
        f"J = {s.objective:.8f}, V_f = {s.values[0] / 1.68781:.6f} kt, zeta_sp = {s.values[1]:.6f}, "
        f"{s.iterations} iterations, {s.evaluations} evaluations"
    )
    # feasible, the flutter constraint active, the damping one not
    assert abs(s.values[0] - fm.VF_MIN) < 1e-7 * fm.VF_MIN
    assert s.values[1] > fm.ZETA_MIN + 0.1
    # KKT at the optimum, from an independent central-difference gradient
    # of the flutter speed (h = 1e-5 relative, ~1e-9 relative accuracy):
    # grad J = lambda grad g with lambda > 0, to 1e-5.
    ac = flexdyn.Aircraft.load(maewing2)
    x0 = ac.values(fm.PARAMS)
    z = s.x_phys / x0
    grad_j = 2 * (z - 1)
    grad_g = np.empty(2)
    for k in range(2):
        h = 1e-5
        zu, zd = z.copy(), z.copy()
        zu[k] += h
        zd[k] -= h
        vu = ac.evaluate(["flutter.speed"], set=dict(zip(fm.PARAMS, x0 * zu)), range=fm.RANGE)[0][0]
        vd = ac.evaluate(["flutter.speed"], set=dict(zip(fm.PARAMS, x0 * zd)), range=fm.RANGE)[0][0]
        grad_g[k] = (vu - vd) / (2 * h) / fm.VF_MIN
    lam = grad_j @ grad_g / (grad_g @ grad_g)
    assert lam > 0
    np.testing.assert_allclose(grad_j, lam * grad_g, rtol=1e-5, atol=1e-7)
    # the unconstrained minimum (the nominal design) is infeasible: the
    # constraint is what moved the design
    v0 = ac.evaluate(["flutter.speed"], range=fm.RANGE)[0][0]
    assert v0 < fm.VF_MIN


def test_finite_difference_slsqp_agrees(maewing2):
    exact = fm.solve_scipy(maewing2)
    fd = fm.solve_scipy(maewing2, exact=False)
    # SciPy's own forward differences (step ~1.5e-8 of z ~ 1) of a flutter
    # speed converged to ~1e-8 ft/s carry gradient errors ~1e-3 relative,
    # which move the computed optimum by ~1e-5 (measured 1.3e-5 in Iyy):
    # agreement to 5e-5. Exact gradients need fewer evaluations.
    np.testing.assert_allclose(fd.x_phys, exact.x_phys, rtol=5e-5)
    assert exact.evaluations < fd.evaluations
