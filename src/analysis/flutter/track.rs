//! Mode tracking across speed: every eigenvalue is followed individually
//! from low to high speed, by first-order prediction where it is
//! unambiguous, else by correlating eigenvectors of neighbouring speeds,
//! with a unique assignment and adaptive step refinement.
//!
//! **Prediction.** With [`TrackOptions::predictor`] (the default), a step
//! whose correlation assignment (below) is weak is matched by
//! [`super::predict::predictor_match`] before it is bisected: every
//! eigenvalue predicted to the next speed by `d lambda = w dA v / (w v)`
//! from both ends, accepted where the prediction error (estimated from the
//! two ends' derivatives) is small against the separation of the
//! eigenvalues. Only the steps it calls ambiguous are bisected (a bisected
//! step's halves are again assigned by correlation, then prediction).
//! Steps the correlation settles go as before the predictor (measured: on
//! mAEWing2's 1001-speed sweep predicting every step cost 32 ms against
//! 22 ms). The correlation of the matched pair is recorded either way (the
//! branch confidence).
//!
//! **Correlation.** With `W(V_k) = V(V_k)^-1` (left eigenvectors as rows,
//! unit-norm right eigenvectors), a right eigenvector `v_j(V_k+1)` is
//! expanded in the basis of `V_k`: `a = W(V_k) v_j(V_k+1)`. Its share in
//! direction `i` is `c_ij = |a_i| / sum_l |a_l|` (in `[0, 1]`, a MAC-like
//! measure that, unlike `|v_i^H v_j|`, separates the members of a
//! conjugate pair and is immune to non-orthogonal eigenvectors). The score
//! multiplies it by an eigenvalue-distance weight
//! `1 / (1 + (|lambda_j - lambda_i^pred| / r_i)^2)` around a linear predictor
//! (radius: four times the predicted change, at least `1e-3 (1 + |lambda_i|)`).
//! Assignment: Hungarian algorithm on the score matrix (maximum total score).
//! Where the smallest assigned score is below `min_correlation`, the step is
//! bisected (up to `max_refinements` levels); a step still weak at the
//! deepest level is accepted and recorded (e.g. at an exact coalescence,
//! where the eigenvectors become parallel).
//!
//! **Budget.** Bisection is also bounded per sweep
//! ([`TrackOptions::max_total_refinements`], by default
//! [`default_refinement_budget`]: 16 per grid step plus 128). Once the budget
//! is spent, weak steps are accepted as they are and recorded, and the
//! result says so ([`Tracking::budget_exhausted`]): where eigenvector
//! correlation means nothing at any step size (eigenvectors that turn
//! faster than any refinement resolves, degenerate inputs), the work stays
//! proportional to the grid instead of `2^max_refinements` per step.

use super::FlutterError;
use crate::linalg::Eigen;
use nalgebra::{Complex, DMatrix};

pub use super::hungarian::hungarian_max;

/// Tracking settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackOptions {
    /// Smallest acceptable assignment score per step (0..1); below it the
    /// step is bisected.
    pub min_correlation: f64,
    /// Maximum bisection depth per grid step.
    pub max_refinements: usize,
    /// Bisection points allowed per sweep, all steps together; `None`:
    /// [`default_refinement_budget`] of the grid.
    pub max_total_refinements: Option<usize>,
    /// Match steps by first-order prediction where it is unambiguous
    /// (module docs); `false`: eigenvector correlation at every step (the
    /// tracker before issue 12).
    pub predictor: bool,
}

impl Default for TrackOptions {
    fn default() -> Self {
        TrackOptions {
            min_correlation: 0.8,
            max_refinements: 8,
            max_total_refinements: None,
            predictor: true,
        }
    }
}

/// The default bisection budget of a sweep over `grid_points` speeds: 16
/// per grid step plus 128. The shipped aircraft need far less (mAEWing2's
/// 1001-speed sweep bisects 57 times); the dense spectra of the random
/// aircraft (`flexdyn::testing`) at a 2 kt step 6.6 (25 modes) and 12 (50
/// modes) per step; a step that needs the full depth 8 costs 255.
pub fn default_refinement_budget(grid_points: usize) -> usize {
    16 * grid_points.saturating_sub(1) + 128
}

/// All eigenvalues of a matrix family followed over speed.
#[derive(Debug, Clone)]
pub struct Tracking {
    /// Speeds (the grid plus refinement points), increasing.
    pub speeds: Vec<f64>,
    /// `values[b][k]`: eigenvalue of branch `b` at `speeds[k]`.
    pub values: Vec<Vec<Complex<f64>>>,
    /// `index[b][k]`: position of branch `b` in the decomposition at `speeds[k]`.
    pub index: Vec<Vec<usize>>,
    /// `correlation[b][k]`: eigenvector correlation of the step into
    /// `speeds[k]` (1 at `k = 0`).
    pub correlation: Vec<Vec<f64>>,
    /// Number of bisection points added.
    pub refinements: usize,
    /// Speeds at the end of steps accepted weak (at the deepest refinement
    /// or after the budget was spent).
    pub weak_steps: Vec<f64>,
    /// The bisection budget of this sweep ([`TrackOptions::max_total_refinements`]).
    pub refinement_budget: usize,
    /// Where the budget ran out: the end speed of the first weak step left
    /// unrefined for lack of budget (`None`: it did not).
    pub budget_exhausted: Option<f64>,
    /// The decompositions at both ends of every step where some branch's
    /// `Re lambda` changes sign (`(k, decomposition at speeds[k])`, `k`
    /// increasing): the crossing refinement starts from them instead of
    /// decomposing the bracket ends again. Only these are kept, so memory
    /// stays proportional to the crossings.
    pub kept: Vec<(usize, Eigen)>,
}

impl Tracking {
    /// A tracking that starts at speed `s0` with the decomposition `e0`:
    /// branch `b` is eigenvalue `b` there, with correlation 1.
    pub(super) fn start(s0: f64, e0: &Eigen, refinement_budget: usize) -> Self {
        let n = e0.len();
        Tracking {
            speeds: vec![s0],
            values: (0..n).map(|b| vec![e0.values[b]]).collect(),
            index: (0..n).map(|b| vec![b]).collect(),
            correlation: vec![vec![1.0]; n],
            refinements: 0,
            weak_steps: vec![],
            refinement_budget,
            budget_exhausted: None,
            kept: vec![],
        }
    }

    /// The kept decomposition at `speeds[k]` ([`Tracking::kept`]).
    pub fn kept_at(&self, k: usize) -> Option<&Eigen> {
        self.kept
            .binary_search_by_key(&k, |(i, _)| *i)
            .ok()
            .map(|i| &self.kept[i].1)
    }

    /// Append the decomposition `e1` at speed `to`, branch `b` continuing
    /// as its pair `assign[b]`, from `from` (the decomposition at the last
    /// speed, branch `b` at `from_perm[b]`), with the correlation `c` of
    /// the step (`c[(i, j)]`: pair `i` of `from`, pair `j` of `e1`).
    pub(super) fn push(
        &mut self,
        from: &Eigen,
        from_perm: &[usize],
        to: f64,
        e1: &Eigen,
        assign: &[usize],
        c: &DMatrix<f64>,
    ) {
        let k = self.speeds.len();
        self.speeds.push(to);
        let mut crossing = false;
        for (b, &j) in assign.iter().enumerate() {
            let z = e1.values[j];
            if let Some(last) = self.values[b].last() {
                crossing |= (last.re < 0.0) != (z.re < 0.0);
            }
            self.values[b].push(z);
            self.index[b].push(j);
            self.correlation[b].push(c[(from_perm[b], j)]);
        }
        if crossing {
            if self.kept.last().is_none_or(|(i, _)| *i + 1 != k) {
                self.kept.push((k - 1, from.clone()));
            }
            self.kept.push((k, e1.clone()));
        }
    }

    /// Minimum correlation along branch `b` (its tracking confidence).
    pub fn confidence(&self, b: usize) -> f64 {
        self.correlation[b].iter().copied().fold(1.0, f64::min)
    }
}

/// State at the end of the tracked part.
struct Head {
    speed: f64,
    eig: Eigen,
    /// branch -> index in `eig`
    perm: Vec<usize>,
    /// previous speed and values per branch, for the predictor
    prev: Option<(f64, Vec<Complex<f64>>)>,
}

/// Correlation `c_ij` of right eigenvector `j` of `to` with direction `i`
/// of `from` (module docs).
pub fn correlation_matrix(from: &Eigen, to: &Eigen) -> DMatrix<f64> {
    // a[(i, j)] = w_i(from) v_j(to); |a_ij| as sqrt(re^2 + im^2): the
    // entries are O(condition), far from overflow, and this is several
    // times faster than hypot
    let mut c = complex_product(&from.left, &to.right).map(abs);
    for mut col in c.column_iter_mut() {
        let total: f64 = col.sum();
        if total > 0.0 {
            col /= total;
        }
    }
    c
}

/// `X Y` for complex matrices as four real products (nalgebra multiplies
/// real matrices with a blocked kernel, complex ones entry by entry).
pub(super) fn complex_product(
    x: &DMatrix<Complex<f64>>,
    y: &DMatrix<Complex<f64>>,
) -> DMatrix<Complex<f64>> {
    let (xr, xi) = (x.map(|z| z.re), x.map(|z| z.im));
    let (yr, yi) = (y.map(|z| z.re), y.map(|z| z.im));
    let re = &xr * &yr - &xi * &yi;
    let im = &xr * &yi + &xi * &yr;
    re.zip_map(&im, Complex::new)
}

/// `|z|` without `hypot`'s overflow guard (magnitudes here are modest).
fn abs(z: Complex<f64>) -> f64 {
    z.norm_sqr().sqrt()
}

/// Distance weight of candidate `lam` against prediction `pred` made from
/// `last` (module docs).
pub fn distance_weight(lam: Complex<f64>, pred: Complex<f64>, last: Complex<f64>) -> f64 {
    DistanceWeight::new(pred, last).at(lam)
}

/// The distance weight around one prediction, its radius computed once.
#[derive(Debug, Clone, Copy)]
struct DistanceWeight {
    pred: Complex<f64>,
    inv_r2: f64,
}

impl DistanceWeight {
    fn new(pred: Complex<f64>, last: Complex<f64>) -> Self {
        let r = (4.0 * abs(pred - last)).max(1e-3 * (1.0 + abs(last)));
        DistanceWeight {
            pred,
            inv_r2: 1.0 / (r * r),
        }
    }
    fn at(&self, lam: Complex<f64>) -> f64 {
        1.0 / (1.0 + (lam - self.pred).norm_sqr() * self.inv_r2)
    }
}

/// Follow every eigenvalue over `grid` (increasing), calling `eig_at` for
/// the decomposition at a speed (also at bisection points).
pub fn track(
    grid: &[f64],
    eig_at: &mut dyn FnMut(f64) -> Result<Eigen, FlutterError>,
    opts: &TrackOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Tracking, FlutterError> {
    track_with(
        grid,
        eig_at,
        &mut |_, _| None,
        &mut |_, _, _, _| None,
        opts,
        progress,
    )
}

/// The predictor match of a step (`result[i] = j`: pair `i` of the
/// decomposition at `from` continues as pair `j` of the one at `to`), or
/// `None` where it is ambiguous or unavailable (the step then goes by
/// correlation). Arguments: `from`, its decomposition, `to`, its
/// decomposition.
pub type LinkAt<'a> = dyn FnMut(f64, &Eigen, f64, &Eigen) -> Option<Vec<usize>> + 'a;

/// Correlation matrix between the decompositions at two speeds, if already
/// known (`None`: the tracker computes it).
pub type CorrelationAt<'a> = dyn FnMut(f64, f64) -> Option<DMatrix<f64>> + 'a;

/// [`track`], taking the correlation of a step from `corr_at(from, to)`
/// when it has it (the sweep computes those of neighbouring grid speeds in
/// parallel, together with the decompositions), and the predictor match
/// from `link_at` (consulted when [`TrackOptions::predictor`] is set).
pub fn track_with(
    grid: &[f64],
    eig_at: &mut dyn FnMut(f64) -> Result<Eigen, FlutterError>,
    corr_at: &mut CorrelationAt<'_>,
    link_at: &mut LinkAt<'_>,
    opts: &TrackOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Tracking, FlutterError> {
    let Some(&s0) = grid.first() else {
        return Err(FlutterError::Range("empty speed grid".into()));
    };
    let e0 = eig_at(s0)?;
    let n = e0.len();
    let budget = opts
        .max_total_refinements
        .unwrap_or_else(|| default_refinement_budget(grid.len()));
    let mut out = Tracking::start(s0, &e0, budget);
    let mut head = Head {
        speed: s0,
        eig: e0,
        perm: (0..n).collect(),
        prev: None,
    };
    for (k, &s) in grid.iter().enumerate().skip(1) {
        let mut src = Sources {
            eig_at: &mut *eig_at,
            corr_at: &mut *corr_at,
            link_at: &mut *link_at,
        };
        head = step(head, s, None, 0, &mut src, opts, &mut out)?;
        progress(k, grid.len());
    }
    Ok(out)
}

/// Where the tracker gets decompositions, correlations and predictor
/// matches.
struct Sources<'s, 'a, 'b, 'c> {
    eig_at: &'s mut (dyn FnMut(f64) -> Result<Eigen, FlutterError> + 'a),
    corr_at: &'s mut CorrelationAt<'b>,
    link_at: &'s mut LinkAt<'c>,
}

/// One step of the tracker from `head` to speed `to`, whose decomposition
/// is `known` if a weak step already computed it.
fn step(
    head: Head,
    to: f64,
    known: Option<Eigen>,
    depth: usize,
    src: &mut Sources<'_, '_, '_, '_>,
    opts: &TrackOptions,
    out: &mut Tracking,
) -> Result<Head, FlutterError> {
    let can_refine = depth < opts.max_refinements && out.refinements < out.refinement_budget;
    let bisect = |head: Head,
                  known: Option<Eigen>,
                  src: &mut Sources<'_, '_, '_, '_>,
                  out: &mut Tracking|
     -> Result<Head, FlutterError> {
        let mid = 0.5 * (head.speed + to);
        out.refinements += 1;
        let h = step(head, mid, None, depth + 1, src, opts, out)?;
        step(h, to, known, depth + 1, src, opts, out)
    };
    let from_grid = known.is_none();
    let e1 = match known.map_or_else(|| (src.eig_at)(to), Ok) {
        Ok(e) => e,
        // A (nearly) defective matrix exactly at this speed: step around it.
        Err(FlutterError::Eigen { .. }) if can_refine => return bisect(head, None, src, out),
        Err(err) => return Err(err),
    };
    let c = from_grid
        .then(|| (src.corr_at)(head.speed, to))
        .flatten()
        .unwrap_or_else(|| correlation_matrix(&head.eig, &e1));
    let (assign, worst, last) = correlation_assign(&head, to, &e1, &c);
    if worst < opts.min_correlation && opts.predictor {
        if let Some(m) = (src.link_at)(head.speed, &head.eig, to, &e1) {
            let assign: Vec<usize> = head.perm.iter().map(|&i| m[i]).collect();
            out.push(&head.eig, &head.perm, to, &e1, &assign, &c);
            return Ok(Head {
                speed: to,
                eig: e1,
                perm: assign,
                prev: Some((head.speed, last)),
            });
        }
    }
    if worst < opts.min_correlation && can_refine {
        return bisect(head, Some(e1), src, out);
    }
    if worst < opts.min_correlation {
        out.weak_steps.push(to);
        if depth < opts.max_refinements && out.budget_exhausted.is_none() {
            out.budget_exhausted = Some(to);
        }
    }
    out.push(&head.eig, &head.perm, to, &e1, &assign, &c);
    Ok(Head {
        speed: to,
        eig: e1,
        perm: assign,
        prev: Some((head.speed, last)),
    })
}

/// The correlation assignment of a step from `head` to `e1` at `to`
/// (module docs: correlation `c` times the distance weight around the
/// linear predictor, Hungarian assignment): per branch the pair of `e1`,
/// the smallest assigned score, and the branch values at `head`.
fn correlation_assign(
    head: &Head,
    to: f64,
    e1: &Eigen,
    c: &DMatrix<f64>,
) -> (Vec<usize>, f64, Vec<Complex<f64>>) {
    let n = head.perm.len();
    // last values per branch
    let last: Vec<Complex<f64>> = head.perm.iter().map(|&i| head.eig.values[i]).collect();
    // linear predictor per branch (no predictor on the first step: eigenvector correlation alone)
    let pred: Option<Vec<Complex<f64>>> = match &head.prev {
        Some((sp, vp)) if head.speed > *sp => Some(
            last.iter()
                .zip(vp)
                .map(|(l, p)| l + (l - p) * ((to - head.speed) / (head.speed - sp)))
                .collect(),
        ),
        _ => None,
    };
    // score[(b, j)] for branch b (at index perm[b] of head) and candidate j
    let weights: Option<Vec<DistanceWeight>> = pred.as_ref().map(|p| {
        p.iter()
            .zip(&last)
            .map(|(p, l)| DistanceWeight::new(*p, *l))
            .collect()
    });
    let score = DMatrix::<f64>::from_fn(n, n, |b, j| {
        let wgt = weights.as_ref().map_or(1.0, |w| w[b].at(e1.values[j]));
        c[(head.perm[b], j)] * wgt
    });
    let assign = hungarian_max(&score);
    let worst = (0..n)
        .map(|b| score[(b, assign[b])])
        .fold(f64::INFINITY, f64::min);
    (assign, worst, last)
}

/// The correlation assignment of a continuation step (used where the
/// predictor match is ambiguous at the smallest step): from the
/// decomposition `e0` at `from` (branch `b` at `perm[b]`, the branch values
/// at the speed before `prev`) to `e1` at `to`. Returns the assignment per
/// branch, its smallest score and the correlation matrix.
pub(super) fn correlation_step(
    from: f64,
    e0: &Eigen,
    perm: &[usize],
    prev: Option<(f64, Vec<Complex<f64>>)>,
    to: f64,
    e1: &Eigen,
) -> (Vec<usize>, f64, DMatrix<f64>) {
    let head = Head {
        speed: from,
        eig: e0.clone(),
        perm: perm.to_vec(),
        prev,
    };
    let c = correlation_matrix(e0, e1);
    let (assign, worst, _) = correlation_assign(&head, to, e1, &c);
    (assign, worst, c)
}
