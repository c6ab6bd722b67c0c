"""Peer check of the turbulence RMS: SciPy's solve_continuous_lyapunov on
the model's own matrices (read entry by entry from flexdyn's A[..], B[..],
C[..] outputs) with the Dryden filter written here, against flexdyn's
rms(..); and the exact gradient from flexdyn against central differences of
the SciPy RMS, both through the Python API. Also: rms(..) and
gust_peak(..) as outputs of Aircraft.evaluate with gradients."""

import numpy as np
import scipy.linalg

import flexdyn

SIGMA, L = 3.0, 500.0


def matrices(ac, set=None):
    """A, the gust column b, the q row c and d of the elastic model."""
    n = sum(1 for p in ac.params() if p.endswith(".frequency_hz"))
    states = ["u", "alpha", "theta", "q"]
    states += [f"eta_{i}" for i in range(1, n + 1)] + [f"etadot_{i}" for i in range(1, n + 1)]
    names = [f"A[{r},{c}]" for r in states for c in states]
    names += [f"B[{r},w_gust]" for r in states] + [f"C[q,{c}]" for c in states] + ["D[q,w_gust]"]
    vals, _ = ac.evaluate(names, set=set)
    k = len(states)
    a = vals[: k * k].reshape(k, k)
    b = vals[k * k : k * k + k]
    c = vals[k * k + k : k * k + 2 * k]
    return a, b, c, vals[-1]


def scipy_rms(ac, set=None):
    """sqrt(C P C^T) of the Dryden-filter-augmented model by SciPy."""
    a, b, c, d = matrices(ac, set)
    speed = (set or {}).get("flight.speed", ac.values(["flight.speed"])[0])
    tau = L / speed
    # H(s) = sigma sqrt(tau) (1 + sqrt(3) tau s) / (1 + tau s)^2, controllable canonical form
    af = np.array([[0.0, 1.0], [-1.0 / tau**2, -2.0 / tau]])
    bf = np.array([0.0, 1.0])
    cf = SIGMA * np.sqrt(tau) * np.array([1.0 / tau**2, np.sqrt(3.0) / tau])
    n = a.shape[0]
    aa = np.zeros((n + 2, n + 2))
    aa[:n, :n] = a
    aa[:n, n:] = np.outer(b, cf)
    aa[n:, n:] = af
    bb = np.concatenate([np.zeros(n), bf])
    cc = np.concatenate([c, d * cf])
    p = scipy.linalg.solve_continuous_lyapunov(aa, -np.outer(bb, bb))
    return float(np.sqrt(cc @ p @ cc))


def test_rms_matches_scipy_lyapunov(maewing2):
    ac = flexdyn.Aircraft.load(maewing2)
    out = f"rms(q,spectrum=dryden,sigma={SIGMA},L={L})"
    wrt = ["rigid.CM_alpha", "modes[0].frequency_hz", "flight.speed"]
    vals, jac = ac.evaluate([out], wrt=wrt)
    ref = scipy_rms(ac)
    print(f"flexdyn rms {vals[0]:.12e}, SciPy {ref:.12e}")
    # two Lyapunov solvers (Bartels-Stewart on nalgebra's Schur form and
    # SciPy's LAPACK trsyl) on the same matrices: rounding only
    assert abs(vals[0] / ref - 1.0) < 1e-9
    # the exact gradient against central differences of the SciPy RMS
    # (step 1e-5 relative: truncation ~1e-10, rounding ~1e-11 / 1e-5)
    x0 = ac.values(wrt)
    for k, name in enumerate(wrt):
        h = 1e-5 * abs(x0[k])
        up = scipy_rms(ac, {name: x0[k] + h})
        dn = scipy_rms(ac, {name: x0[k] - h})
        fd = (up - dn) / (2 * h)
        print(f"d rms / d {name}: exact {jac[0, k]:.8e}, SciPy central difference {fd:.8e}")
        assert abs(jac[0, k] - fd) <= 1e-5 * abs(fd) + 1e-12


def test_gust_outputs_evaluate_with_gradients(maewing2):
    ac = flexdyn.Aircraft.load(maewing2)
    outs = ["gust_peak(q,H=100,U=5)", "n0(q,spectrum=dryden,sigma=3)", "rms(nz_cg,spectrum=dryden)"]
    vals, jac = ac.evaluate(outs, wrt=["rigid.CM_q"])
    assert np.all(np.isfinite(vals)) and np.all(vals > 0)
    assert jac.shape == (3, 1) and np.all(np.isfinite(jac))
