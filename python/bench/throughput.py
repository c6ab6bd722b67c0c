"""Throughput (evaluations per second) of a UQ study's evaluation (flutter
speed and short-period damping, no derivatives) four ways:

1. one Python process, ``Aircraft.evaluate`` per sample (one thread);
2. one Python process, ``Aircraft.evaluate_batch`` (rayon on all cores);
3. a local Dask cluster (``--workers`` processes x 1 thread, batches of
   the study's ``batch`` size through ``evaluate_batch``);
4. the JSON-lines server (``flexdyn serve``), ``evaluate_batch`` requests
   of the same batch size.

    python python/bench/throughput.py studies/maewing2_uq.toml --samples 2000

Prints a Markdown table. Same samples, same numbers in every column (the
script checks it).
"""

import argparse
import json
import os
import subprocess
import time

import numpy as np

import flexdyn
from flexdyn import uq


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("study")
    ap.add_argument("--samples", type=int, default=2000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--bin", default=os.path.join(os.path.dirname(__file__), "..", "..", "target", "release", "flexdyn"))
    a = ap.parse_args()
    study = uq.load_study(a.study)
    X = uq.draw(study, a.samples)
    names = [u.param for u in study.uncertain]
    ac = flexdyn.Aircraft.load(study.aircraft_file)
    rows = []

    t = time.perf_counter()
    loop = np.full((len(X), len(study.outputs)), np.nan)
    for k, x in enumerate(X):
        for i, o in enumerate(study.outputs):
            try:
                loop[k, i] = ac.evaluate([o], set=dict(zip(names, x)), model=study.model, range=study.range)[0][0]
            except flexdyn.FlexdynError:
                pass
    rows.append(("one process, `evaluate` per sample and output (1 thread)", time.perf_counter() - t))

    t = time.perf_counter()
    batch = uq.run(study, None, a.samples)
    rows.append((f"one process, `evaluate_batch` (rayon, {os.cpu_count()} threads)", time.perf_counter() - t))
    assert np.array_equal(np.isnan(batch.values), np.isnan(loop)) and np.allclose(batch.values, loop, equal_nan=True)

    from dask.distributed import Client, LocalCluster

    with LocalCluster(n_workers=a.workers, threads_per_worker=1, processes=True, dashboard_address=None) as c, Client(c) as client:
        client.wait_for_workers(a.workers)
        uq.run(study, client, 2 * a.workers, threads=1)  # warm the workers (import, aircraft cache)
        t = time.perf_counter()
        dist = uq.run(study, client, a.samples, threads=1)
        rows.append((f"local Dask cluster, {a.workers} workers x 1 thread, batches of {study.batch}", time.perf_counter() - t))
    assert np.array_equal(dist.values, batch.values, equal_nan=True)

    reqs = [json.dumps({"id": 0, "op": "load", "aircraft": study.aircraft_file})]
    for s in range(0, len(X), study.batch):
        designs = [dict(zip(names, map(float, x))) for x in X[s : s + study.batch]]
        reqs.append(json.dumps({"id": s, "op": "evaluate_batch", "session": "s1", "designs": designs, "outputs": study.outputs,
                                "model": study.model, "range": study.range, "partial": True}))
    t = time.perf_counter()
    # the server reads files only inside its root: the aircraft file's folder
    root = os.path.dirname(os.path.abspath(study.aircraft_file))
    serve = [a.bin, "serve", "--root", root]
    out = subprocess.run(serve, input="\n".join(reqs) + "\n", capture_output=True, text=True, check=True).stdout
    rows.append((f"`flexdyn serve`, `evaluate_batch` requests of {study.batch} (rayon, {os.cpu_count()} threads)", time.perf_counter() - t))
    served = np.array([[np.nan if v is None else v for v in r["values"]] for line in out.splitlines()[1:] for r in json.loads(line)["results"]])
    assert np.array_equal(served, batch.values, equal_nan=True)

    print(f"{a.samples} samples of {os.path.relpath(a.study)}, outputs {', '.join(study.outputs)}, range {study.range}\n")
    print("| how | wall (s) | evaluations/s |\n|---|---|---|")
    for how, wall in rows:
        print(f"| {how} | {wall:.2f} | {a.samples / wall:.0f} |")


if __name__ == "__main__":
    main()
