"""Monte-Carlo on Dask: a local two-worker cluster gives, sample by sample,
the numbers of independent single evaluations; the study file is checked
field by field."""

import json
import subprocess
import sys

import numpy as np
import pytest

import flexdyn
from flexdyn import FlexdynError, uq

STUDY = """
aircraft = "{aircraft}"
samples = 24
seed = 7
range = "30kt..150kt"
batch = 5

[[uncertain]]
param = "modes[0].CL_eta"
distribution = "uniform"
relative = 0.10

[[uncertain]]
param = "mass.iyy"
distribution = "normal"
cv = 0.05
"""


@pytest.fixture
def study_file(tmp_path, maewing2):
    p = tmp_path / "uq.toml"
    p.write_text(STUDY.format(aircraft=maewing2))
    return p


def test_local_two_worker_cluster_matches_single_evaluations(study_file, maewing2):
    from dask.distributed import Client, LocalCluster

    study = uq.load_study(str(study_file))
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, Client(
        cluster
    ) as client:
        client.wait_for_workers(2)
        result = uq.run(study, client, threads=1)
        # both workers took tasks (5 batches of <= 5 samples)
        assert result.workers == 2
    assert result.values.shape == (24, 2)
    # the draws: reproducible, in their distributions' supports
    np.testing.assert_array_equal(result.samples, uq.draw(study))
    nominal = flexdyn.Aircraft.load(maewing2).values(["modes[0].CL_eta", "mass.iyy"])
    lo, hi = sorted(nominal[0] * np.array([0.9, 1.1]))
    assert ((result.samples[:, 0] >= lo) & (result.samples[:, 0] <= hi)).all()
    # every sample equals its own single evaluation (independent of
    # batching, workers and order)
    ac = flexdyn.Aircraft.load(maewing2)
    failures = {(d, o) for d, o, _, _ in result.failures}
    for k, x in enumerate(result.samples):
        for i, out in enumerate(study.outputs):
            try:
                v = ac.evaluate([out], set={"modes[0].CL_eta": x[0], "mass.iyy": x[1]}, range=study.range)[0][0]
            except FlexdynError:
                assert (k, i) in failures and np.isnan(result.values[k, i])
                continue
            assert result.values[k, i] == v
    s = uq.summary(study, result)
    vf = s["outputs"][0]
    assert vf["count"] + sum(vf["failures"].values()) == 24
    assert vf["p05"] <= vf["p50"] <= vf["p95"]
    assert abs(vf["mean"] - np.nanmean(result.values[:, 0])) < 1e-9 * vf["mean"]


def test_cli_in_process_json_and_csv(study_file, tmp_path):
    csv = tmp_path / "samples.csv"
    p = subprocess.run(
        [sys.executable, "-m", "flexdyn.uq", str(study_file), "--in-process", "--samples", "6", "--json", "--csv", str(csv)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert p.returncode == 0, p.stderr
    doc = json.loads(p.stdout)
    assert doc["samples"] == 6 and [o["name"] for o in doc["outputs"]] == ["flutter.speed", "short_period.zeta"]
    rows = csv.read_text().splitlines()
    assert rows[0] == "modes[0].CL_eta,mass.iyy,flutter.speed,short_period.zeta" and len(rows) == 7
    # the CSV's damping column is the summary's sample mean
    zeta = [float(r.split(",")[3]) for r in rows[1:]]
    assert abs(np.mean(zeta) - doc["outputs"][1]["mean"]) < 1e-12


@pytest.mark.parametrize(
    "edit, field",
    [
        (lambda s: s.replace('"uniform"', '"triangular"'), "uncertain[0].distribution"),
        (lambda s: s.replace("modes[0].CL_eta", "modes[0].CL_etaa"), "uncertain[0].param"),
        (lambda s: s.replace("cv = 0.05", "cv = 0.05\nstd = 0.1"), "uncertain[1]"),
        (lambda s: s.replace("samples = 24", "samples = 0"), "samples"),
        (lambda s: "sampels = 3\n" + s, "sampels"),
        (lambda s: s.replace('range = "30kt..150kt"', 'range = "30kt"'), "range"),
    ],
)
def test_study_errors_name_the_field(tmp_path, maewing2, edit, field):
    p = tmp_path / "bad.toml"
    p.write_text(edit(STUDY.format(aircraft=maewing2)))
    with pytest.raises(FlexdynError) as e:
        uq.load_study(str(p))
    assert (e.value.kind, e.value.field) == ("input", field), e.value


def test_study_file_is_read_with_a_bound(tmp_path):
    """The study file goes through flexdyn's reader: a folder (or a named
    pipe, which would block) is an input error naming it."""
    with pytest.raises(FlexdynError) as e:
        uq.load_study(str(tmp_path))
    assert e.value.kind == "input" and str(tmp_path) in e.value.message and "a directory" in e.value.message
