"""NumPy/LAPACK timings on flexdyn's benchmark matrices (issue 12; README,
Performance). Not part of the build: run it in a throwaway venv

    python3 -m venv /tmp/venv-perf && /tmp/venv-perf/bin/pip install numpy
    cargo run --release --example export_matrices -- /tmp/flexdyn-matrices.json
    OPENBLAS_NUM_THREADS=1 /tmp/venv-perf/bin/python benches/numpy_eig.py /tmp/flexdyn-matrices.json

For each matrix: the median over repeated runs of `numpy.linalg.eig(A)`
(LAPACK dgeev: eigenvalues and right eigenvectors) and of
`eig(A)` + `inv(V)` (the left eigenvectors flexdyn also returns), in
microseconds; and for mAEWing2 the three decompositions of the "full
analysis" (rigid, elastic, SEA) together. One BLAS thread, as flexdyn's
kernels run sequentially.

With a second argument, e.g. `target/numpy_eig.json`, the random-aircraft
medians are also written there as JSON (`{"states": [...], "eig_us": [...],
"eig_inv_us": [...]}`); `cargo run --release --example scaling_chart` draws
them beside flexdyn's per-speed decomposition when that file exists.
"""

import json
import sys
import timeit

import numpy as np


def median_us(stmt, number):
    runs = timeit.repeat(stmt, number=number, repeat=15)
    return sorted(runs)[len(runs) // 2] / number * 1e6


def main(path, out=None):
    doc = json.load(open(path))
    table = {"numpy": np.__version__, "states": [], "eig_us": [], "eig_inv_us": []}
    print("numpy", np.__version__)
    mats = {k: np.array(v) for k, v in doc["maewing2"].items()}
    print("maewing2: rigid + elastic + SEA eig: %.1f us" % median_us(
        lambda: [np.linalg.eig(a) for a in mats.values()], 2000))
    print("maewing2: rigid + elastic + SEA eig + inv: %.1f us" % median_us(
        lambda: [np.linalg.inv(np.linalg.eig(a)[1]) for a in mats.values()], 2000))
    if "geri_6dof" in doc:
        g = {k: np.array(v) for k, v in doc["geri_6dof"].items()}
        print("geri six-DOF: rigid + elastic + SEA eig: %.1f us" % median_us(
            lambda: [np.linalg.eig(a) for a in g.values()], 1000))
        print("geri six-DOF: elastic (21 states) eig: %.1f us" % median_us(
            lambda: np.linalg.eig(g["elastic"]), 2000))
        sweep = [np.array(a) for a in doc["geri_6dof_sweep"]]
        print("geri six-DOF: 1001 sweep matrices (20 states), eigvals only: %.2f ms" % (
            median_us(lambda: [np.linalg.eigvals(a) for a in sweep], 3) / 1e3))
        print("geri six-DOF: 1001 sweep matrices (20 states), eig: %.2f ms" % (
            median_us(lambda: [np.linalg.eig(a) for a in sweep], 3) / 1e3))
    for modes, rows in doc["random_elastic"].items():
        a = np.array(rows)
        n = a.shape[0]
        number = max(3, int(3e5 / n ** 2.5))
        t_eig = median_us(lambda: np.linalg.eig(a), number)
        t_inv = median_us(lambda: np.linalg.inv(np.linalg.eig(a)[1]), number)
        print("%3s modes (%3d states): eig %.1f us, eig + inv %.1f us" % (modes, n, t_eig, t_inv))
        table["states"].append(n)
        table["eig_us"].append(t_eig)
        table["eig_inv_us"].append(t_inv)
    if out is not None:
        with open(out, "w") as f:
            json.dump(table, f, indent=1)
        print("wrote", out)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "flexdyn-matrices.json",
         sys.argv[2] if len(sys.argv) > 2 else None)
