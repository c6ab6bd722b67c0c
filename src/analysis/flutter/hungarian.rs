//! The unique assignment of the tracker: maximum-weight perfect matching
//! (Hungarian algorithm) on a score matrix.

use nalgebra::DMatrix;

/// Maximum-weight perfect assignment (Hungarian algorithm, O(n^3)) on a
/// square score matrix: `result[row] = column`.
pub fn hungarian_max(score: &DMatrix<f64>) -> Vec<usize> {
    let n = score.nrows();
    assert_eq!(n, score.ncols(), "hungarian_max: square score matrix");
    if n == 0 {
        return vec![];
    }
    // If every row's best column is a different one, taking them is optimal
    // (no assignment can beat each row's own maximum): the usual case of a
    // well-resolved tracking step.
    let best: Vec<usize> = score
        .row_iter()
        .map(|r| {
            (0..n)
                .filter(|&j| r[j].is_finite())
                .max_by(|&a, &b| r[a].total_cmp(&r[b]))
                .unwrap_or(0)
        })
        .collect();
    let mut taken = vec![false; n];
    if best
        .iter()
        .all(|&j| !std::mem::replace(&mut taken[j], true))
    {
        return best;
    }
    // minimize cost = max - score; 1-based potentials (e-maxx formulation)
    let big = score
        .iter()
        .copied()
        .filter(|x| x.is_finite())
        .fold(0.0, f64::max);
    let cost = |i: usize, j: usize| {
        let s = score[(i, j)];
        if s.is_finite() {
            big - s
        } else {
            big + 1.0
        }
    };
    let inf = f64::INFINITY;
    let mut u = vec![0.0; n + 1];
    let mut v = vec![0.0; n + 1];
    let mut p = vec![0usize; n + 1]; // p[j] = row matched to column j (1-based)
    let mut way = vec![0usize; n + 1];
    let mut minv = vec![inf; n + 1];
    let mut used = vec![false; n + 1];
    for i in 1..=n {
        p[0] = i;
        let mut j0 = 0;
        minv.fill(inf);
        used.fill(false);
        loop {
            used[j0] = true;
            let i0 = p[j0];
            let mut delta = inf;
            let mut j1 = 0;
            for j in 1..=n {
                if !used[j] {
                    let cur = cost(i0 - 1, j - 1) - u[i0] - v[j];
                    if cur < minv[j] {
                        minv[j] = cur;
                        way[j] = j0;
                    }
                    if minv[j] < delta {
                        delta = minv[j];
                        j1 = j;
                    }
                }
            }
            for j in 0..=n {
                if used[j] {
                    u[p[j]] += delta;
                    v[j] -= delta;
                } else {
                    minv[j] -= delta;
                }
            }
            j0 = j1;
            if p[j0] == 0 {
                break;
            }
        }
        loop {
            let j1 = way[j0];
            p[j0] = p[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    let mut ans = vec![0usize; n];
    for j in 1..=n {
        if p[j] > 0 {
            ans[p[j] - 1] = j - 1;
        }
    }
    ans
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hungarian_beats_greedy() {
        // greedy takes (0,0)=0.9 then (1,1)=0.1: total 1.0; optimum 0.8+0.8
        let s = DMatrix::from_row_slice(2, 2, &[0.9, 0.8, 0.8, 0.1]);
        assert_eq!(hungarian_max(&s), vec![1, 0]);
        let s = DMatrix::from_row_slice(3, 3, &[0.1, 0.2, 0.95, 0.9, 0.3, 0.1, 0.2, 0.85, 0.3]);
        assert_eq!(hungarian_max(&s), vec![2, 0, 1]);
        // rows competing for one column: the full algorithm decides
        let s = DMatrix::from_row_slice(3, 3, &[0.9, 0.1, 0.0, 0.8, 0.7, 0.0, 0.0, 0.6, 0.5]);
        assert_eq!(hungarian_max(&s), vec![0, 1, 2]);
    }

    /// Against brute force over all permutations, on random score matrices
    /// (many with shared row maxima, so both paths run).
    #[test]
    fn hungarian_is_optimal() {
        fn best_total(s: &DMatrix<f64>, row: usize, used: &mut Vec<bool>) -> f64 {
            if row == s.nrows() {
                return 0.0;
            }
            let mut best = f64::NEG_INFINITY;
            for j in 0..s.ncols() {
                if !used[j] {
                    used[j] = true;
                    best = best.max(s[(row, j)] + best_total(s, row + 1, used));
                    used[j] = false;
                }
            }
            best
        }
        for n in 1..=6 {
            for seed in 0..40 {
                let s = crate::testutil::Lcg(100 * n as u64 + seed)
                    .mat(n, n)
                    .map(|x| (x * 4.0).round() / 4.0);
                let a = hungarian_max(&s);
                let mut seen = vec![false; n];
                assert!(
                    a.iter().all(|&j| !std::mem::replace(&mut seen[j], true)),
                    "a permutation"
                );
                let total: f64 = (0..n).map(|i| s[(i, a[i])]).sum();
                let opt = best_total(&s, 0, &mut vec![false; n]);
                assert!(
                    (total - opt).abs() < 1e-12,
                    "n {n} seed {seed}: {total} vs {opt}"
                );
            }
        }
    }
}
