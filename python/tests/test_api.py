"""flexdyn.Aircraft: values against the library's own CLI-independent
checks (finite differences, a modified file), errors with kind and field,
batches in order, pickling."""

import json
import pickle
import re
import subprocess

import numpy as np
import pytest

import flexdyn
from flexdyn import FlexdynError

from conftest import FPS_PER_KT

P = ["modes[0].frequency_hz", "mass.iyy", "rigid.CM_alpha"]
OUTS = ["short_period.zeta", "aeroelastic_1.frequency_hz", "residue(q,delta_4,aeroelastic_1)", "flutter.speed"]
RANGE = "30kt..150kt"


def test_load_params_values(aircraft, maewing2, server_bin):
    names = aircraft.params()
    # the same registry, in the same order, as the CLI's `flexdyn params`
    cli = json.loads(
        subprocess.run([server_bin, "params", maewing2, "--json"], check=True, capture_output=True, text=True).stdout
    )
    assert names == [p["name"] for p in cli["params"]] and names[4] == "mass.iyy"
    assert aircraft.name == "mAEWing2" and aircraft.units == "us"
    # values straight from the file's text
    text = open(maewing2).read()
    assert aircraft.values(["mass.iyy"])[0] == float(re.search(r"iyy = ([0-9.]+)", text).group(1))
    assert len(aircraft.values()) == len(names)
    assert "short_period.zeta" in aircraft.outputs()
    assert "CL_alpha" in aircraft.outputs("sea") and "CL_alpha" not in aircraft.outputs("elastic")


def test_jacobian_matches_central_differences(aircraft):
    x0 = aircraft.values(P)
    v, jac = aircraft.evaluate(OUTS, wrt=P, range=RANGE)
    assert v.shape == (4,) and jac.shape == (4, 3)
    # paper-verified value at the nominal design (README: BFF 65.7 kt)
    assert abs(v[3] / FPS_PER_KT - 65.73) < 0.01
    # Central differences, h = 1e-5 relative: truncation ~1e-10, round-off
    # ~1e-11 relative; crossing speeds are Newton-converged to round-off.
    # 1e-6 relative (of the row's largest scaled entry) fails for any wrong
    # column, sign or scale.
    for j, p in enumerate(P):
        h = 1e-5 * abs(x0[j])
        up, _ = aircraft.evaluate(OUTS, set={p: x0[j] + h}, range=RANGE)
        dn, _ = aircraft.evaluate(OUTS, set={p: x0[j] - h}, range=RANGE)
        fd = (up - dn) / (2 * h)
        for i in range(len(OUTS)):
            scale = max(abs(jac[i] * x0).max() / abs(x0[j]), 1e-12)
            assert abs(jac[i, j] - fd[i]) <= 1e-6 * scale, (OUTS[i], p, jac[i, j], fd[i])


def test_set_is_the_same_as_a_modified_file(aircraft, maewing2):
    text = open(maewing2).read()
    changed = flexdyn.Aircraft.loads(text.replace("iyy = 0.8725", "iyy = 0.95"), "changed")
    a, _ = aircraft.evaluate(OUTS, set={"mass.iyy": 0.95}, range=RANGE)
    b, _ = changed.evaluate(OUTS, range=RANGE)
    nominal, _ = aircraft.evaluate(OUTS, range=RANGE)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, nominal)


def test_comma_syntax_and_no_jacobian(aircraft):
    v1, j1 = aircraft.evaluate("short_period.zeta, A[q,alpha]")
    v2, _ = aircraft.evaluate(["short_period.zeta", "A[q,alpha]"], wrt=["mass.iyy"])
    assert j1 is None
    np.testing.assert_array_equal(v1, v2)


def test_hessian_matches_differences_of_the_jacobian(aircraft):
    w = ["modes[0].frequency_hz", "rigid.CM_alpha"]
    x0 = aircraft.values(w)
    v, jac, hs = aircraft.evaluate(["short_period.wn", "flutter.speed"], wrt=w, range=RANGE, hessian=True)
    assert hs[1] is None  # crossings: first order only
    H = hs[0]
    np.testing.assert_array_equal(H, H.T)
    # d(jacobian row)/dp by central differences, h = 1e-4 relative:
    # truncation ~1e-8 relative, so 1e-5 relative.
    for k, p in enumerate(w):
        h = 1e-4 * abs(x0[k])
        _, ju = aircraft.evaluate(["short_period.wn"], wrt=w, set={p: x0[k] + h})
        _, jd = aircraft.evaluate(["short_period.wn"], wrt=w, set={p: x0[k] - h})
        fd = (ju[0] - jd[0]) / (2 * h)
        np.testing.assert_allclose(H[:, k], fd, rtol=1e-5, atol=1e-9 * abs(H).max())


@pytest.mark.parametrize(
    "kwargs, kind, field",
    [
        (dict(outputs=["short_period.damping"]), "bad_output", "outputs[0]"),
        (dict(outputs=["short_period.zeta", "dutch_roll.zeta"]), "unknown_name", "outputs[1]"),
        (dict(outputs=["short_period.zeta"], wrt=["mass.iyy", "mass.iyyy"]), "unknown_name", "wrt[1]"),
        (dict(outputs=["short_period.zeta"], set={"mass.iyyy": 1.0}), "unknown_name", "set.mass.iyyy"),
        (dict(outputs=["short_period.zeta"], set={"mass.iyy": "heavy"}), "bad_request", "set.mass.iyy"),
        (dict(outputs=["short_period.zeta"], set={"mass.iyy": -1.0}), "invalid_argument", "set.mass.iyy"),
        (dict(outputs=["short_period.zeta"], set={"mass.iyy": float("nan")}), "invalid_argument", "set.mass.iyy"),
        (dict(outputs=["flutter.speed"]), "invalid_argument", "range"),
        (dict(outputs=["flutter.speed"], range="150kt..30kt"), "invalid_argument", "range"),
        (dict(outputs=["flutter.speed"], range="30kt..40kt"), "unavailable", "outputs[0]"),
        (dict(outputs=["short_period.zeta"], model="stiff"), "unknown_name", "model"),
        (dict(outputs=["short_period.zeta"], hessian=True), "invalid_argument", "hessian"),
        (dict(outputs=[]), "bad_request", "outputs"),
    ],
)
def test_errors_name_the_field(aircraft, kwargs, kind, field):
    with pytest.raises(FlexdynError) as e:
        aircraft.evaluate(**kwargs)
    assert (e.value.kind, e.value.field) == (kind, field), e.value
    assert str(e.value) and str(e.value) == e.value.message


def test_load_errors(tmp_path):
    with pytest.raises(FlexdynError) as e:
        flexdyn.Aircraft.load(tmp_path / "missing.toml")
    assert e.value.kind == "input"
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\n[mass]\nweigth = 3\n')
    with pytest.raises(FlexdynError) as e:
        flexdyn.Aircraft.load(bad)
    assert e.value.kind == "input" and "weigth" in str(e.value)


def test_batch_in_order_equals_single_evaluations(aircraft):
    freqs = [5.0, 5.54, 6.0, 6.5, 7.0, 7.5]
    designs = [{"modes[0].frequency_hz": f} for f in freqs]
    v, jac = aircraft.evaluate_batch(designs, OUTS, wrt=P, range=RANGE, set={"mass.iyy": 0.9})
    assert v.shape == (6, 4) and jac.shape == (6, 4, 3)
    for k, f in enumerate(freqs):
        v1, j1 = aircraft.evaluate(OUTS, wrt=P, range=RANGE, set={"mass.iyy": 0.9, "modes[0].frequency_hz": f})
        np.testing.assert_array_equal(v[k], v1)
        np.testing.assert_array_equal(jac[k], j1)
    # array form with names, one rayon thread: identical
    v2, _ = aircraft.evaluate_batch(
        np.array([[f] for f in freqs]), OUTS, names=["modes[0].frequency_hz"], range=RANGE, set={"mass.iyy": 0.9}, threads=1
    )
    np.testing.assert_array_equal(v, v2)


def test_batch_failures_raise_or_return(aircraft):
    designs = [{"mass.iyy": 0.9}, {"mass.iyyy": 1.0}, {"mass.iyy": 1.0}]
    outs = ["short_period.zeta", "flutter.speed"]
    with pytest.raises(FlexdynError) as e:
        aircraft.evaluate_batch(designs, outs, range=RANGE)
    assert (e.value.kind, e.value.field) == ("unknown_name", "designs[1].mass.iyyy")
    v, _, failures = aircraft.evaluate_batch(designs, outs, range="30kt..40kt", errors="return")
    where = {(d, o): err.kind for d, o, err in failures}
    assert where == {(0, 1): "unavailable", (1, None): "unknown_name", (2, 1): "unavailable"}
    assert np.isnan(v[1]).all() and np.isnan(v[[0, 2], 1]).all()
    single, _ = aircraft.evaluate(["short_period.zeta"], set={"mass.iyy": 1.0})
    assert v[2, 0] == single[0]


def test_pickle_round_trip(aircraft):
    again = pickle.loads(pickle.dumps(aircraft))
    assert again.params() == aircraft.params()
    np.testing.assert_array_equal(again.evaluate(OUTS, range=RANGE)[0], aircraft.evaluate(OUTS, range=RANGE)[0])
    err = pickle.loads(pickle.dumps(FlexdynError("m", "unknown_name", "wrt[0]")))
    assert (str(err), err.kind, err.field) == ("m", "unknown_name", "wrt[0]")


def test_files_are_read_with_a_bound_and_work_is_bounded(aircraft, maewing2, tmp_path):
    """Special files are refused unopened (a named pipe would block), with
    the reason; the text is the file's; the server's work bounds hold in
    process too."""
    import os

    fifo = tmp_path / "pipe.toml"
    os.mkfifo(fifo)
    for path, what in [(fifo, "a named pipe"), (tmp_path, "a directory")]:
        with pytest.raises(FlexdynError) as e:
            flexdyn.Aircraft.load(path)
        assert (e.value.kind, e.value.field) == ("input", "path") and what in e.value.message, e.value
    assert aircraft.text == open(maewing2).read()
    with pytest.raises(FlexdynError) as e:
        aircraft.evaluate(["flutter.speed"], range="1kt..90000kt")
    assert (e.value.kind, e.value.field) == ("invalid_argument", "range") and "100000" in e.value.message
    with pytest.raises(FlexdynError) as e:
        aircraft.evaluate_batch([{}] * 100001, ["short_period.zeta"])
    assert (e.value.kind, e.value.field) == ("invalid_argument", "designs")
