//! The sweep: decompositions on a speed grid (computed ahead by worker
//! threads), tracking, branch naming, and the crossings found between
//! neighbouring speeds, refined in parallel.

use super::crossing::{refine_crossing, Refined};
use super::predict;
use super::track;
use super::{continuation, Method};
use super::{
    Branch, Direction, FlutterError, FlutterSweep, InstabilityPoint, PointEigen, PointKind,
    SpeedSystem, SweepOptions, TrackingStatus,
};
use crate::analysis::modes::{identify, PoleKind};
use crate::linalg::{eigen, Eigen};
use crate::model::ModelKind;
use nalgebra::DMatrix;
use std::f64::consts::PI;

pub(super) fn eig_of<S: SpeedSystem>(
    sys: &S,
    speed: f64,
) -> Result<(DMatrix<f64>, Eigen), FlutterError> {
    let a = sys.matrix(speed)?;
    let e = eigen(&a).map_err(|source| FlutterError::Eigen { speed, source })?;
    Ok((a, e))
}

/// Sweep any [`SpeedSystem`]: track, name branches, find and refine every
/// crossing. The decompositions at the grid speeds (and the correlations of
/// neighbouring ones) are computed by as many worker threads as rayon's
/// global pool has, in blocks, while the tracker runs on the calling thread;
/// the crossings are refined in parallel on rayon's pool.
///
/// With [`Method::Continuation`] the speeds are chosen by the
/// continuation's step control instead (`continuation` module docs); the
/// branches, names and crossings are found from the tracking the same way.
pub fn sweep<S: SpeedSystem + Sync>(
    sys: &S,
    opts: &SweepOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<FlutterSweep, FlutterError> {
    let (t, e0) = match opts.method {
        Method::Grid => grid_tracking(sys, opts, progress)?,
        Method::Continuation => continuation::continuation(sys, opts, progress)?,
    };
    finish(sys, opts, t, &e0)
}

/// The tracking over the fixed grid, and the decomposition at its first
/// speed.
fn grid_tracking<S: SpeedSystem + Sync>(
    sys: &S,
    opts: &SweepOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<(track::Tracking, Eigen), FlutterError> {
    let grid = opts.grid()?;
    let e0 = eig_of(sys, grid[0])?.1;
    // The grid's decompositions and the correlations of neighbouring grid
    // speeds are computed a block at a time by worker threads (as many as
    // rayon's pool has; blocks dealt round-robin), while this thread tracks
    // the blocks before them; what bisection adds, the tracker computes
    // itself. (Plain threads rather than rayon tasks: the tracker would
    // otherwise compete with spinning idle workers.)
    let workers = rayon::current_num_threads().max(1);
    let block_len = Block::len(e0.len());
    let t = std::thread::scope(|scope| {
        let grid = &grid;
        let channels: Vec<std::sync::mpsc::Receiver<Block>> = (0..workers)
            .map(|w| {
                let (tx, rx) = std::sync::mpsc::sync_channel::<Block>(1);
                scope.spawn(move || {
                    let starts = (0..grid.len()).step_by(block_len).skip(w).step_by(workers);
                    for start in starts {
                        if tx
                            .send(Block::compute(sys, grid, start, block_len))
                            .is_err()
                        {
                            break; // the tracker stopped
                        }
                    }
                });
                rx
            })
            .collect();
        let pre = std::cell::RefCell::new(Prefetch::new(sys, grid, channels));
        let mut eig_at = |v: f64| pre.borrow_mut().eigen(v);
        let mut corr_at = |from: f64, to: f64| pre.borrow_mut().correlation(from, to);
        let mut link_at =
            |from: f64, e0: &Eigen, to: f64, e1: &Eigen| pre.borrow_mut().link(from, e0, to, e1);
        track::track_with(
            grid,
            &mut eig_at,
            &mut corr_at,
            &mut link_at,
            &opts.track,
            progress,
        )
    })?;
    Ok((t, e0))
}

/// Branches (named at the first speed) and refined crossings of a tracking.
fn finish<S: SpeedSystem + Sync>(
    sys: &S,
    opts: &SweepOptions,
    t: track::Tracking,
    e0: &Eigen,
) -> Result<FlutterSweep, FlutterError> {
    let n = e0.len();
    // Names from the identification at the first speed (paper Tables 5, 10).
    let poles = identify(e0, sys.states());
    let mut names = vec![String::new(); n];
    let mut ident = vec![0.0; n];
    for p in &poles {
        names[p.index] = p.mode.clone();
        ident[p.index] = p.confidence;
        if p.kind == PoleKind::Oscillatory {
            let conj = p.lambda().conj();
            if let Some(j) = (0..n)
                .filter(|&j| j != p.index && names[j].is_empty())
                .min_by(|&a, &b| {
                    (e0.values[a] - conj)
                        .norm()
                        .total_cmp(&(e0.values[b] - conj).norm())
                })
            {
                names[j] = format!("{}_conj", p.mode);
                ident[j] = p.confidence;
            }
        }
    }
    for (j, nm) in names.iter_mut().enumerate() {
        if nm.is_empty() {
            *nm = format!("pole_{j}");
        }
    }
    let scale = e0.values.iter().map(|z| z.norm()).fold(1.0, f64::max);
    let tiny = 1e-9 * scale;
    let mut branches = Vec::new();
    for b in 0..n {
        let vals = &t.values[b];
        if vals.iter().all(|z| z.im < -tiny) {
            continue; // the mirror of a reported Im > 0 branch
        }
        branches.push(Branch {
            name: names[b].clone(),
            identification: ident[b],
            confidence: t.confidence(b),
            re: vals.iter().map(|z| z.re).collect(),
            im: vals.iter().map(|z| z.im).collect(),
            wn: vals.iter().map(|z| z.norm()).collect(),
            zeta: vals
                .iter()
                .map(|z| crate::analysis::quantity::wn_zeta(*z).1)
                .collect(),
            track_index: b,
        });
    }
    // Crossings of Re lambda = 0 between neighbouring tracked speeds.
    // Each bracket is refined independently, in parallel.
    use rayon::prelude::*;
    let mut brackets = Vec::new();
    for (bi, br) in branches.iter().enumerate() {
        let b = br.track_index;
        for k in 0..t.speeds.len().saturating_sub(1) {
            let (r0, r1) = (t.values[b][k].re, t.values[b][k + 1].re);
            if (r0 < 0.0 && r1 >= 0.0) || (r0 >= 0.0 && r1 < 0.0) {
                brackets.push((bi, b, k, r0, r1));
            }
        }
    }
    let refined: Vec<Result<Refined, FlutterError>> = brackets
        .par_iter()
        .map(|&(_, b, k, _, _)| refine_crossing(sys, &t, b, k, opts.tol))
        .collect();
    let mut points = Vec::new();
    for (&(bi, _, _, r0, r1), p) in brackets.iter().zip(refined) {
        let br = &branches[bi];
        let p = p?;
        let oscillatory = p.lambda.im.abs() > tiny;
        if oscillatory && p.lambda.im < 0.0 {
            continue; // reported by the conjugate branch
        }
        points.push(InstabilityPoint {
            kind: if oscillatory && br.name.starts_with("phugoid") {
                PointKind::Phugoid
            } else if oscillatory {
                PointKind::Flutter
            } else {
                PointKind::Divergence
            },
            branch: br.name.clone(),
            branch_index: bi,
            speed: p.speed,
            frequency_hz: if oscillatory {
                p.lambda.im / (2.0 * PI)
            } else {
                0.0
            },
            wn: p.lambda.norm(),
            direction: if r1 >= r0 {
                Direction::Destabilizing
            } else {
                Direction::Restabilizing
            },
            slope: p.dlambda_dv.re,
            residual: p.lambda.re.abs(),
            converged: p.converged,
            eigenpair: PointEigen {
                lambda: p.lambda,
                right: p.right,
                left: p.left,
                dlambda_dv: p.dlambda_dv,
                a: p.a,
            },
        });
    }
    points.sort_by(|a, b| a.speed.total_cmp(&b.speed));
    let tracking = TrackingStatus::of(&t);
    Ok(FlutterSweep {
        tracking,
        kind: ModelKind::Elastic,
        method: opts.method,
        speeds: t.speeds,
        branches,
        points,
        refinements: t.refinements,
        weak_steps: t.weak_steps,
    })
}

/// Decompositions and neighbour correlations of a block of grid speeds.
struct Block {
    /// Grid index of `eig[0]`.
    start: usize,
    eig: Vec<Option<Result<Eigen, FlutterError>>>,
    /// `corr[i]`: from grid speed `start + i` to `start + i + 1`.
    corr: Vec<Option<DMatrix<f64>>>,
}

impl Block {
    /// Grid speeds per block: small blocks keep the working set in cache
    /// (decomposing the whole grid up front was measured slower).
    const LEN: usize = 64;

    /// Grid speeds per block for `n` states: [`Block::LEN`], or fewer where
    /// a block would hold more than about 16 MB (per speed: the right and
    /// left eigenvectors, `2 n^2` complex numbers, and the correlation
    /// matrix, `n^2` reals: `40 n^2` bytes). Up to five blocks are alive at
    /// once (one being tracked, one queued and one being computed per
    /// worker): with 64-speed blocks a 204-state sweep peaked at 453 MB.
    fn len(n: usize) -> usize {
        (16_000_000 / (40 * n * n).max(1)).clamp(4, Self::LEN)
    }

    /// The block from grid index `start`, of [`Block::len`] speeds.
    fn compute<S: SpeedSystem>(sys: &S, grid: &[f64], start: usize, len: usize) -> Block {
        let end = (start + len).min(grid.len());
        let eig: Vec<_> = grid[start..end]
            .iter()
            .map(|&v| Some(eig_of(sys, v).map(|x| x.1)))
            .collect();
        let corr = eig
            .windows(2)
            .map(|w| match (&w[0], &w[1]) {
                (Some(Ok(e0)), Some(Ok(e1))) if e0.len() == e1.len() => {
                    Some(track::correlation_matrix(e0, e1))
                }
                _ => None,
            })
            .collect();
        Block { start, eig, corr }
    }

    fn contains(&self, k: usize) -> bool {
        (self.start..self.start + self.eig.len()).contains(&k)
    }
}

/// The tracker's source of grid decompositions: block `b` comes from
/// worker `b mod workers`, so taking the workers in turn gives the blocks
/// in grid order; speeds off the grid (bisection) or not delivered are
/// computed here.
struct Prefetch<'a, S> {
    sys: &'a S,
    position: std::collections::HashMap<u64, usize>,
    block: Option<Block>,
    workers: Vec<std::sync::mpsc::Receiver<Block>>,
    /// Worker of the next block.
    next: usize,
}

/// The predictor match of a step (asked for only where the correlation is
/// weak): the state matrices at both ends and at the midpoint are assembled
/// here, the curvature is `4 (A0 - 2 A_mid + A1)` (about `A'' h^2`).
fn link_assembled<S: SpeedSystem>(
    sys: &S,
    from: f64,
    e0: &Eigen,
    to: f64,
    e1: &Eigen,
) -> Option<Vec<usize>> {
    let a0 = sys.matrix(from).ok()?;
    let a1 = sys.matrix(to).ok()?;
    let am = sys.matrix(0.5 * (from + to)).ok()?;
    let curv = (&a0 - am * 2.0 + &a1) * 4.0;
    predict::predictor_match(e0, &a0, e1, &a1, &curv)
}

impl<'a, S: SpeedSystem> Prefetch<'a, S> {
    fn new(sys: &'a S, grid: &[f64], workers: Vec<std::sync::mpsc::Receiver<Block>>) -> Self {
        Prefetch {
            sys,
            position: grid
                .iter()
                .enumerate()
                .map(|(k, v)| (v.to_bits(), k))
                .collect(),
            block: None,
            workers,
            next: 0,
        }
    }

    fn eigen(&mut self, v: f64) -> Result<Eigen, FlutterError> {
        if let Some(&k) = self.position.get(&v.to_bits()) {
            // blocks come in order; skip to the one holding k
            while self
                .block
                .as_ref()
                .is_none_or(|b| b.start + b.eig.len() <= k)
            {
                let Some(rx) = self.workers.get(self.next) else {
                    break;
                };
                match rx.recv() {
                    Ok(b) => self.block = Some(b),
                    Err(_) => break,
                }
                self.next = (self.next + 1) % self.workers.len();
            }
            if let Some(b) = self.block.as_mut().filter(|b| b.contains(k)) {
                if let Some(r) = b.eig[k - b.start].take() {
                    return r;
                }
            }
        }
        eig_of(self.sys, v).map(|x| x.1)
    }

    fn link(&mut self, from: f64, e0: &Eigen, to: f64, e1: &Eigen) -> Option<Vec<usize>> {
        link_assembled(self.sys, from, e0, to, e1)
    }

    fn correlation(&mut self, from: f64, to: f64) -> Option<DMatrix<f64>> {
        let i = *self.position.get(&from.to_bits())?;
        let j = *self.position.get(&to.to_bits())?;
        let b = self.block.as_mut()?;
        (j == i + 1 && b.contains(i) && b.contains(j))
            .then(|| b.corr[i - b.start].take())
            .flatten()
    }
}
