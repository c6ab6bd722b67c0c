"""`flexdyn serve` as a subprocess: a scripted session with bad requests
mixed in, one answer per line, in order; values equal the Python API's and
the Jacobian matches central differences through the server."""

import json
import subprocess

import numpy as np

import flexdyn
from conftest import ROOT

OUTS = ["short_period.zeta", "flutter.speed"]
WRT = ["modes[0].frequency_hz", "mass.iyy"]


def session(server_bin, requests, root=ROOT):
    """Answers to `requests` from `flexdyn serve --root ROOT` (the tests run
    in a temporary folder; the aircraft files are in the repository)."""
    lines = [r if isinstance(r, str) else json.dumps(r) for r in requests]
    p = subprocess.run(
        [server_bin, "serve", "--root", str(root)],
        input="\n".join(lines) + "\n",
        capture_output=True,
        text=True,
        timeout=300,
        check=True,
    )
    answers = [json.loads(a) for a in p.stdout.splitlines()]
    assert len(answers) == len(lines), p.stdout
    return answers


def test_scripted_session(server_bin, maewing2):
    ev = {"op": "evaluate", "session": "s1", "outputs": OUTS, "wrt": WRT, "range": "30kt..150kt"}
    h = [1e-5 * 6.0, 1e-5 * 0.8725]
    script = [
        {"id": 1, "op": "load", "aircraft": maewing2},
        "this is not json",
        {"id": 2, **ev, "set": {"modes[0].frequency_hz": 6.0}},
        {"id": 3, "op": "evaluat", "session": "s1"},
        {"id": 4, **ev, "wrt": ["mass.iyyy"]},
        {"id": 5, **ev, "set": {"mass.iyy": "heavy"}},
        {"id": 6, **ev, "range": "30kt..40kt"},
        {"id": 7, **ev, "set": {"modes[0].frequency_hz": 6.0 + h[0]}, "wrt": []},
        {"id": 8, **ev, "set": {"modes[0].frequency_hz": 6.0 - h[0]}, "wrt": []},
        {"id": 9, **ev, "set": {"modes[0].frequency_hz": 6.0, "mass.iyy": 0.8725 + h[1]}, "wrt": []},
        {"id": 10, **ev, "set": {"modes[0].frequency_hz": 6.0, "mass.iyy": 0.8725 - h[1]}, "wrt": []},
        {"id": 11, "op": "evaluate_batch", "session": "s1", "outputs": OUTS, "range": "30kt..150kt",
         "designs": [{"modes[0].frequency_hz": 6.0}, {"bogus": 1}, {"modes[0].frequency_hz": 7.0}]},
        {"id": 12, "op": "close", "session": "s1"},
        {"id": 13, **ev},
    ]
    a = session(server_bin, script)
    assert [x["id"] for x in a] == [1, None, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13]
    assert a[0]["ok"] and a[0]["params"] == flexdyn.Aircraft.load(maewing2).params()
    kinds = {x["id"]: (x["error"]["kind"], x["error"]["field"]) for x in a if not x["ok"]}
    assert kinds == {
        None: ("parse", None),
        3: ("unknown_op", "op"),
        4: ("unknown_name", "wrt[0]"),
        5: ("bad_request", "set.mass.iyy"),
        6: ("unavailable", "outputs[1]"),
        13: ("unknown_session", "session"),
    }
    # the same numbers as the Python API (one evaluation path)
    ac = flexdyn.Aircraft.load(maewing2)
    v, jac = ac.evaluate(OUTS, wrt=WRT, set={"modes[0].frequency_hz": 6.0}, range="30kt..150kt")
    assert a[2]["values"] == v.tolist() and a[2]["jacobian"] == jac.tolist()
    # and the Jacobian against central differences through the server
    # (h = 1e-5 relative: ~1e-6 relative accuracy for the crossing speed)
    J = np.array(a[2]["jacobian"])
    for k, (up, dn) in enumerate([(a[7], a[8]), (a[9], a[10])]):
        fd = (np.array(up["values"]) - np.array(dn["values"])) / (2 * h[k])
        np.testing.assert_allclose(J[:, k], fd, rtol=2e-5)
    # the batch: in order, the bad design answered in its entry
    r = a[11]["results"]
    assert [x["ok"] for x in r] == [True, False, True]
    assert r[0]["values"] == a[2]["values"]
    assert r[1]["error"]["field"] == "designs[1].bogus"
    assert r[2]["values"][1] > r[0]["values"][1]  # stiffer first mode, later flutter


def test_root_and_limits(server_bin, maewing2, tmp_path):
    """Paths outside the root are refused unopened and unquoted; an
    oversized line and an oversized batch are answered and the server goes
    on."""
    secret = tmp_path / "secret.toml"
    secret.write_text("root:SECRET-7f3a:19000:0:99999:7:::\n")
    big = "x" * (16 * 2**20 + 1)
    a = session(
        server_bin,
        [
            {"id": 1, "op": "load", "aircraft": str(secret)},
            {"id": 2, "op": "load", "aircraft": "../" * 8 + "etc/passwd"},
            big,
            {"id": 3, "op": "load", "aircraft": maewing2},
            {"id": 4, "op": "evaluate_batch", "session": "s1", "outputs": ["short_period.zeta"], "designs": [{}] * 100001},
            {"id": 5, "op": "evaluate", "session": "s1", "outputs": ["flutter.speed"], "range": "1kt..90000kt"},
        ],
    )
    assert [x["id"] for x in a] == [1, 2, None, 3, 4, 5]
    assert a[0]["error"]["kind"] == a[1]["error"]["kind"] == "outside_root"
    assert "SECRET" not in json.dumps(a)
    assert a[2]["error"]["kind"] == "bad_request" and "16 MiB" in a[2]["error"]["message"]
    assert a[3]["ok"]
    assert (a[4]["error"]["kind"], a[4]["error"]["field"]) == ("invalid_argument", "designs")
    assert (a[5]["error"]["kind"], a[5]["error"]["field"]) == ("invalid_argument", "range")
