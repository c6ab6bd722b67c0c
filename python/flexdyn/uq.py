"""Monte-Carlo uncertainty studies of flutter speed and short-period damping
on Dask: ``python -m flexdyn.uq STUDY [--scheduler ADDRESS]``.

A study file (TOML)::

    aircraft = "maewing2.toml"     # relative to the study file
    samples = 100000
    seed = 2018                    # numpy Generator seed: reproducible samples
    model = "elastic"              # rigid | elastic | sea (default elastic)
    range = "30kt..150kt"          # speed range of the flutter search
    outputs = ["flutter.speed", "short_period.zeta"]   # the default
    batch = 500                    # designs per task (one evaluate_batch call)

    [[uncertain]]
    param = "modes[0].CL_eta"      # a registry name (flexdyn params FILE)
    distribution = "uniform"
    relative = 0.10                # nominal * (1 -+ 0.10); or lower = .., upper = ..

    [[uncertain]]
    param = "mass.iyy"
    distribution = "normal"
    cv = 0.05                      # std = cv * |mean|; or std = ..; mean defaults to nominal

The samples are drawn in the client (so the numbers do not depend on the
cluster), split into batches, and each batch is one task: a worker loads
the aircraft once (cached per process) and calls ``evaluate_batch`` on it.
Samples whose output does not exist (no flutter crossing in the range:
``unavailable``) or whose design is invalid (a negative inertia drawn from
a normal distribution: ``invalid_argument``) are counted by kind, not
averaged.
"""

from __future__ import annotations

import argparse
import functools
import json
import math
import os
import sys
import time
import tomllib
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import Aircraft, FlexdynError
from ._flexdyn import read_text

DEFAULT_OUTPUTS = ["flutter.speed", "short_period.zeta"]


@dataclass
class Uncertain:
    param: str
    distribution: str
    # uniform: bounds; normal: mean and std
    a: float
    b: float


@dataclass
class Study:
    path: str
    aircraft_file: str
    aircraft_text: str
    samples: int
    seed: int
    model: str
    range: Optional[str]
    outputs: List[str]
    batch: int
    uncertain: List[Uncertain] = field(default_factory=list)


def _err(path: str, key: str, message: str) -> FlexdynError:
    return FlexdynError(f"{path}: field `{key}`: {message}", "input", key)


def _number(path: str, key: str, table: Dict[str, Any], name: str) -> Optional[float]:
    if name not in table:
        return None
    x = table[name]
    if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
        raise _err(path, key + "." + name, f"expected a finite number, found {x!r}")
    return float(x)


def load_study(path: str) -> Study:
    """Read and check a study file; errors are ``FlexdynError(kind="input")``
    naming the field."""
    # flexdyn's bounded reader: regular files only (a named pipe would
    # block), at most 64 MiB; FlexdynError(kind="input") naming the path
    source = read_text(path)
    try:
        doc = tomllib.loads(source)
    except tomllib.TOMLDecodeError as e:
        raise FlexdynError(f"{path}: not valid TOML: {e}", "input", None) from e
    known = {"aircraft", "samples", "seed", "model", "range", "outputs", "batch", "uncertain", "name", "description"}
    for k in doc:
        if k not in known:
            raise _err(path, k, f"unknown key (expected one of {', '.join(sorted(known))})")
    if not isinstance(doc.get("aircraft"), str):
        raise _err(path, "aircraft", "expected the aircraft file (a path relative to the study)")
    aircraft_file = os.path.join(os.path.dirname(os.path.abspath(path)), doc["aircraft"])
    aircraft = Aircraft.load(aircraft_file)
    text = aircraft.text  # the document as loaded (read once, bounded)

    def integer(key: str, default: int, low: int) -> int:
        x = doc.get(key, default)
        if isinstance(x, bool) or not isinstance(x, int) or x < low:
            raise _err(path, key, f"expected an integer >= {low}, found {x!r}")
        return x

    samples = integer("samples", 1000, 1)
    seed = integer("seed", 0, 0)
    batch = integer("batch", 500, 1)
    model = doc.get("model", "elastic")
    if model not in ("rigid", "elastic", "sea"):
        raise _err(path, "model", f"expected rigid, elastic or sea, found {model!r}")
    rng = doc.get("range")
    if rng is not None and not isinstance(rng, str):
        raise _err(path, "range", f"expected a speed range such as \"30kt..150kt\", found {rng!r}")
    outputs = doc.get("outputs", DEFAULT_OUTPUTS)
    if not (isinstance(outputs, list) and outputs and all(isinstance(o, str) for o in outputs)):
        raise _err(path, "outputs", "expected a non-empty list of output names")
    entries = doc.get("uncertain", [])
    if not isinstance(entries, list) or not entries:
        raise _err(path, "uncertain", "expected at least one [[uncertain]] table")
    params = aircraft.params()
    uncertain = []
    for i, u in enumerate(entries):
        key = f"uncertain[{i}]"
        if not isinstance(u, dict):
            raise _err(path, key, "expected a table")
        for k in u:
            if k not in {"param", "distribution", "relative", "lower", "upper", "mean", "std", "cv"}:
                raise _err(path, f"{key}.{k}", "unknown key (expected param, distribution, relative, lower, upper, mean, std, cv)")
        p = u.get("param")
        if p not in params:
            raise _err(path, f"{key}.param", f"unknown parameter {p!r} (`flexdyn params FILE` lists them)")
        nominal = float(aircraft.values([p])[0])
        dist = u.get("distribution")
        if dist == "uniform":
            rel, lo, hi = (_number(path, key, u, n) for n in ("relative", "lower", "upper"))
            if rel is not None and lo is None and hi is None:
                if rel < 0:
                    raise _err(path, f"{key}.relative", "expected a non-negative fraction")
                lo, hi = sorted((nominal * (1 - rel), nominal * (1 + rel)))
            elif rel is None and lo is not None and hi is not None:
                if not lo <= hi:
                    raise _err(path, f"{key}.upper", f"expected lower <= upper, found {lo} and {hi}")
            else:
                raise _err(path, key, "uniform: give `relative`, or `lower` and `upper`")
            uncertain.append(Uncertain(p, dist, lo, hi))
        elif dist == "normal":
            mean = _number(path, key, u, "mean")
            mean = nominal if mean is None else mean
            std, cv = _number(path, key, u, "std"), _number(path, key, u, "cv")
            if (std is None) == (cv is None):
                raise _err(path, key, "normal: give `std` or `cv` (one of them)")
            std = std if std is not None else cv * abs(mean)
            if std < 0:
                raise _err(path, key, "normal: the standard deviation must be non-negative")
            uncertain.append(Uncertain(p, dist, mean, std))
        else:
            raise _err(path, f"{key}.distribution", f"expected \"uniform\" or \"normal\", found {dist!r}")
    # Outputs and range are checked once, at the nominal design: a name or
    # syntax error is the study's; an output that merely does not exist at
    # the nominal design (no crossing in range) is a result.
    try:
        aircraft.evaluate(outputs, model=model, range=rng)
    except FlexdynError as e:
        if e.kind in ("bad_output", "unknown_name", "invalid_argument", "bad_request"):
            key = "range" if e.field == "range" else "outputs"
            raise _err(path, key, e.message) from e
    return Study(path, aircraft_file, text, samples, seed, model, rng, list(outputs), batch, uncertain)


def draw(study: Study, n: Optional[int] = None) -> np.ndarray:
    """The samples, ``(n, len(uncertain))``, from ``numpy.random.default_rng(seed)``."""
    n = study.samples if n is None else n
    rng = np.random.default_rng(study.seed)
    cols = []
    for u in study.uncertain:
        if u.distribution == "uniform":
            cols.append(rng.uniform(u.a, u.b, n))
        else:
            cols.append(rng.normal(u.a, u.b, n))
    return np.column_stack(cols)


@functools.lru_cache(maxsize=8)
def _aircraft(text: str, name: str) -> Aircraft:
    return Aircraft.loads(text, name)


def run_batch(
    text: str,
    name: str,
    rows: np.ndarray,
    names: Sequence[str],
    outputs: Sequence[str],
    model: str,
    range: Optional[str],
    threads: Optional[int] = None,
) -> Tuple[np.ndarray, List[Tuple[int, Optional[int], str, str]]]:
    """One task: ``evaluate_batch`` of ``rows`` (values, failures as
    ``(row, output or None, kind, message)``). Runs on a worker."""
    ac = _aircraft(text, name)
    values, _, failures = ac.evaluate_batch(
        rows, list(outputs), names=list(names), model=model, range=range, errors="return", threads=threads
    )
    return values, [(d, o, e.kind, e.message) for d, o, e in failures]


@dataclass
class Result:
    samples: np.ndarray
    values: np.ndarray
    failures: List[Tuple[int, Optional[int], str, str]]
    wall_s: float
    workers: int

    @property
    def throughput(self) -> float:
        """Evaluated designs per second of wall time."""
        return len(self.values) / self.wall_s if self.wall_s > 0 else float("inf")


def run(study: Study, client: Any = None, samples: Optional[int] = None, threads: Optional[int] = None) -> Result:
    """Draw the samples and evaluate them: on a Dask ``client`` (one task per
    batch, results gathered in order), or in this process when ``client`` is
    ``None`` (``evaluate_batch`` on all cores)."""
    X = draw(study, samples)
    names = [u.param for u in study.uncertain]
    starts = range(0, len(X), study.batch)
    chunks = [X[s : s + study.batch] for s in starts]
    args = (study.aircraft_text, study.aircraft_file)
    tail = (names, study.outputs, study.model, study.range, threads)
    t0 = time.perf_counter()
    if client is None:
        parts = [run_batch(*args, c, *tail) for c in chunks]
        workers = 1
    else:
        futures = [client.submit(run_batch, *args, c, *tail, pure=False) for c in chunks]
        parts = client.gather(futures)
        workers = len(client.scheduler_info().get("workers", {}))
    wall = time.perf_counter() - t0
    values = np.vstack([p[0] for p in parts]) if parts else np.empty((0, len(study.outputs)))
    failures = [(s + d, o, k, m) for s, (_, fs) in zip(starts, parts) for d, o, k, m in fs]
    return Result(X, values, failures, wall, workers)


def summary(study: Study, result: Result) -> Dict[str, Any]:
    """Statistics per output over the samples where it exists."""
    out: Dict[str, Any] = {
        "study": study.path,
        "aircraft": study.aircraft_file,
        "model": study.model,
        "range": study.range,
        "samples": int(len(result.values)),
        "seed": study.seed,
        "uncertain": [
            {"param": u.param, "distribution": u.distribution}
            | ({"lower": u.a, "upper": u.b} if u.distribution == "uniform" else {"mean": u.a, "std": u.b})
            for u in study.uncertain
        ],
        "wall_s": result.wall_s,
        "workers": result.workers,
        "throughput_per_s": result.throughput,
        "outputs": [],
    }
    whole = [d for d, o, _, _ in result.failures if o is None]
    for i, name in enumerate(study.outputs):
        col = result.values[:, i]
        ok = ~np.isnan(col)
        kinds: Dict[str, int] = {}
        for d, o, k, _ in result.failures:
            if o is None or o == i:
                kinds[k] = kinds.get(k, 0) + 1
        x = col[ok]
        stats: Dict[str, Any] = {"name": name, "count": int(ok.sum()), "failures": kinds}
        if len(x):
            p = np.percentile(x, [5, 50, 95])
            stats |= {
                "mean": float(x.mean()),
                "std": float(x.std(ddof=1)) if len(x) > 1 else 0.0,
                "min": float(x.min()),
                "p05": float(p[0]),
                "p50": float(p[1]),
                "p95": float(p[2]),
                "max": float(x.max()),
            }
        out["outputs"].append(stats)
    out["invalid_designs"] = len(whole)
    return out


def _text(s: Dict[str, Any]) -> str:
    lines = [
        f"{s['samples']} samples of {os.path.relpath(s['aircraft'])} ({s['model']} model, range {s['range']}), seed {s['seed']}",
        f"{s['wall_s']:.2f} s on {s['workers']} worker(s): {s['throughput_per_s']:.0f} evaluations/s",
        "",
        f"{'output':<22} {'count':>7} {'mean':>12} {'std':>12} {'p05':>12} {'p50':>12} {'p95':>12}  failures",
    ]
    for o in s["outputs"]:
        f = ", ".join(f"{k}: {n}" for k, n in sorted(o["failures"].items())) or "-"
        if o["count"]:
            lines.append(
                f"{o['name']:<22} {o['count']:>7} {o['mean']:>12.6g} {o['std']:>12.6g} {o['p05']:>12.6g} "
                f"{o['p50']:>12.6g} {o['p95']:>12.6g}  {f}"
            )
        else:
            lines.append(f"{o['name']:<22} {0:>7} {'-':>12} {'-':>12} {'-':>12} {'-':>12} {'-':>12}  {f}")
    return "\n".join(lines)


def write_csv(path: str, study: Study, result: Result) -> None:
    """One row per sample: the uncertain inputs, then the outputs (empty
    where an output failed)."""
    with open(path, "w", encoding="utf-8") as f:
        f.write(",".join([u.param for u in study.uncertain] + study.outputs) + "\n")
        for x, y in zip(result.samples, result.values):
            cells = [repr(float(v)) for v in x] + ["" if math.isnan(v) else repr(float(v)) for v in y]
            f.write(",".join(cells) + "\n")


def main(argv: Optional[Sequence[str]] = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m flexdyn.uq", description=__doc__.split("\n\n")[0])
    ap.add_argument("study", help="UQ study file (TOML)")
    ap.add_argument("--scheduler", help="Dask scheduler address (tcp://host:8786); default: a local cluster")
    ap.add_argument("--workers", type=int, default=2, help="local cluster: worker processes (default 2)")
    ap.add_argument("--threads", type=int, default=None, help="rayon threads per task (default: 1 on a local cluster, all cores in-process)")
    ap.add_argument("--in-process", action="store_true", help="no Dask: evaluate_batch in this process")
    ap.add_argument("--samples", type=int, help="override the study's sample count")
    ap.add_argument("--json", action="store_true", help="print one JSON document")
    ap.add_argument("--csv", help="write the samples and outputs to this CSV file")
    args = ap.parse_args(argv)
    try:
        study = load_study(args.study)
        if args.samples is not None and args.samples < 1:
            raise FlexdynError("--samples: expected at least 1", "invalid_argument", "samples")
        if args.in_process:
            result = run(study, None, args.samples, args.threads)
        else:
            from dask.distributed import Client, LocalCluster

            if args.scheduler:
                with Client(args.scheduler) as client:
                    result = run(study, client, args.samples, args.threads)
            else:
                threads = 1 if args.threads is None else args.threads
                with LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, Client(cluster) as client:
                    client.wait_for_workers(args.workers)
                    result = run(study, client, args.samples, threads)
    except FlexdynError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    s = summary(study, result)
    if args.csv:
        write_csv(args.csv, study, result)
    print(json.dumps(s, indent=2) if args.json else _text(s))
    return 0


if __name__ == "__main__":
    sys.exit(main())
