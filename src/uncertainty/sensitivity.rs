//! Global sensitivity: Morris elementary effects for screening, then first-order and total
//! Sobol' indices with bootstrap confidence intervals for the inputs that matter.
//!
//! Both work in the unit cube of the inputs (each coordinate the probability of its input's
//! distribution), so effects compare across inputs of different units: a Morris effect is
//! the change of a quantity per unit of an input's probability range.
//!
//! - Morris (1991), with µ* = mean |EE| of Campolongo, Cariboni & Saltelli (2007): `r`
//!   trajectories of k + 1 points on a `levels`-level grid, each moving one input by
//!   Δ = levels / (2 (levels − 1)) in a random order and direction.
//! - Saltelli et al. (2010), "Variance based sensitivity analysis of model output", Comput.
//!   Phys. Commun. 181, 259–270: matrices A, B (N × k, from one 2k-dimensional scrambled
//!   Sobol' sequence) and A_B^(i) (A with column i from B) for each selected input i;
//!   first order V_i = (1/N) Σ f(B)(f(A_B^(i)) − f(A)) (their Table 2, (b)), total by
//!   Jansen (1999) V_Ti = (1/2N) Σ (f(A) − f(A_B^(i)))² (Table 2, (f)), both over the
//!   variance of f(A) ∪ f(B). Unselected inputs vary in A and B too, so the indices of the
//!   selected inputs are those of the full model.
//! - Percentile bootstrap over the N rows (Efron & Tibshirani 1993) for the intervals.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use super::sobol::{MAX_DIMENSIONS, SamplingError, Sobol};
use crate::engine::presets::{Distribution, InputTarget, UncertainInput};

/// A Morris trajectory: k + 1 unit-cube points, the input moved at each step and the signed
/// step.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Trajectory {
    pub points: Vec<Vec<f64>>,
    pub moved: Vec<usize>,
    pub step: Vec<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MorrisDesign {
    pub inputs: usize,
    pub levels: usize,
    pub trajectories: Vec<Trajectory>,
}

/// Largest number of Morris trajectories.
pub const MAX_TRAJECTORIES: usize = 10_000;

fn out_of_range(field: &'static str, value: usize, allowed: &str) -> SamplingError {
    SamplingError::OutOfRange {
        field,
        value,
        allowed: allowed.into(),
    }
}

impl MorrisDesign {
    /// `r` trajectories over `k` inputs on a `levels`-level grid (even, 4..=20), seeded.
    pub fn new(k: usize, r: usize, levels: usize, seed: u64) -> Result<Self, SamplingError> {
        if !(1..=1000).contains(&k) {
            return Err(out_of_range("inputs", k, "1..=1000"));
        }
        if !(2..=MAX_TRAJECTORIES).contains(&r) {
            return Err(out_of_range("trajectories", r, "2..=10000"));
        }
        if !(4..=20).contains(&levels) || !levels.is_multiple_of(2) {
            return Err(out_of_range("levels", levels, "even, 4..=20"));
        }
        let p = levels as f64;
        let delta = p / (2.0 * (p - 1.0));
        // Lower grid values from which a step of Δ stays inside [0, 1].
        let starts = levels / 2;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let trajectories = (0..r)
            .map(|_| {
                let mut x: Vec<f64> = (0..k)
                    .map(|_| rng.random_range(0..starts) as f64 / (p - 1.0))
                    .collect();
                let up: Vec<bool> = (0..k).map(|_| rng.random::<bool>()).collect();
                for i in 0..k {
                    if !up[i] {
                        x[i] += delta;
                    }
                }
                let mut order: Vec<usize> = (0..k).collect();
                for i in (1..k).rev() {
                    let j = rng.random_range(0..=i);
                    order.swap(i, j);
                }
                let mut points = vec![x.clone()];
                let mut step = Vec::with_capacity(k);
                for &i in &order {
                    let s = if up[i] { delta } else { -delta };
                    x[i] += s;
                    points.push(x.clone());
                    step.push(s);
                }
                Trajectory {
                    points,
                    moved: order,
                    step,
                }
            })
            .collect();
        Ok(Self {
            inputs: k,
            levels,
            trajectories,
        })
    }

    /// Every point, trajectory after trajectory (r (k + 1) of them).
    pub fn points(&self) -> Vec<Vec<f64>> {
        self.trajectories
            .iter()
            .flat_map(|t| t.points.iter().cloned())
            .collect()
    }
}

/// Morris statistics of one input for one quantity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MorrisIndex {
    pub input: usize,
    /// Mean elementary effect (signed).
    pub mu: f64,
    /// Mean |elementary effect|: the importance measure.
    pub mu_star: f64,
    /// Standard deviation of the effects: interaction or nonlinearity.
    pub sigma: f64,
    /// Effects computed (both points of the step gave a finite value).
    pub effects: usize,
}

/// The Morris indices `[quantity][input]` from the outputs at [`MorrisDesign::points`]
/// (None for a failed point; a step with a failed or non-finite end is skipped).
pub fn morris_indices(
    design: &MorrisDesign,
    outputs: &[Option<Vec<f64>>],
    quantities: usize,
) -> Vec<Vec<MorrisIndex>> {
    let k = design.inputs;
    let mut ee = vec![vec![Vec::new(); k]; quantities];
    for (t, traj) in design.trajectories.iter().enumerate() {
        let base = t * (k + 1);
        for (j, (&i, &s)) in traj.moved.iter().zip(&traj.step).enumerate() {
            let (Some(Some(y0)), Some(Some(y1))) =
                (outputs.get(base + j), outputs.get(base + j + 1))
            else {
                continue;
            };
            for q in 0..quantities {
                let d = (y1[q] - y0[q]) / s;
                if d.is_finite() {
                    ee[q][i].push(d);
                }
            }
        }
    }
    ee.into_iter()
        .map(|per_input| {
            per_input
                .into_iter()
                .enumerate()
                .map(|(input, e)| {
                    let n = e.len() as f64;
                    let mu = e.iter().sum::<f64>() / n;
                    let mu_star = e.iter().map(|v| v.abs()).sum::<f64>() / n;
                    let sigma = if e.len() > 1 {
                        (e.iter().map(|v| (v - mu).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
                    } else {
                        f64::NAN
                    };
                    MorrisIndex {
                        input,
                        mu,
                        mu_star,
                        sigma,
                        effects: e.len(),
                    }
                })
                .collect()
        })
        .collect()
}

/// The Saltelli design: A and B over all `inputs`, A_B^(i) for each selected input.
#[derive(Debug, Clone, PartialEq)]
pub struct SaltelliDesign {
    pub n: usize,
    pub inputs: usize,
    pub selected: Vec<usize>,
    pub a: Vec<Vec<f64>>,
    pub b: Vec<Vec<f64>>,
}

impl SaltelliDesign {
    /// `n` base samples (a power of two keeps the Sobol' balance) over `k` inputs, with A
    /// the first k and B the last k coordinates of a scrambled 2k-dimensional Sobol'
    /// sequence from `seed`.
    pub fn new(n: usize, k: usize, selected: &[usize], seed: u64) -> Result<Self, SamplingError> {
        if !(1..=MAX_DIMENSIONS / 2).contains(&k) {
            return Err(out_of_range(
                "inputs",
                k,
                "1..=32 (Sobol' dimensions 2k <= 64)",
            ));
        }
        if !(2..=1 << 20).contains(&n) {
            return Err(out_of_range("base samples", n, "2..=1048576"));
        }
        if let Some(&bad) = selected.iter().find(|&&i| i >= k) {
            return Err(out_of_range("selected input", bad, &format!("0..{k}")));
        }
        let pts = Sobol::scrambled(2 * k, seed)?.points(n);
        let a = pts.iter().map(|p| p[..k].to_vec()).collect();
        let b = pts.iter().map(|p| p[k..].to_vec()).collect();
        Ok(Self {
            n,
            inputs: k,
            selected: selected.to_vec(),
            a,
            b,
        })
    }

    /// Every point: A (n rows), B (n), then A_B^(i) (n each) in the order of `selected`.
    pub fn points(&self) -> Vec<Vec<f64>> {
        let mut out = self.a.clone();
        out.extend(self.b.iter().cloned());
        for &i in &self.selected {
            out.extend(self.a.iter().zip(&self.b).map(|(a, b)| {
                let mut r = a.clone();
                r[i] = b[i];
                r
            }));
        }
        out
    }
}

/// First-order and total Sobol' index of one selected input for one quantity, with the
/// bootstrap interval at the requested confidence.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SobolIndex {
    pub input: usize,
    pub first: f64,
    pub first_low: f64,
    pub first_high: f64,
    pub total: f64,
    pub total_low: f64,
    pub total_high: f64,
    /// Rows of the design with finite values in A, B and every A_B^(i).
    pub rows: usize,
}

/// (first, total) indices of every selected input from the rows `rows` of the outputs.
fn estimate(fa: &[f64], fb: &[f64], fab: &[Vec<f64>], rows: &[usize]) -> Vec<(f64, f64)> {
    let n = rows.len() as f64;
    let mean = rows.iter().map(|&j| fa[j] + fb[j]).sum::<f64>() / (2.0 * n);
    let var = rows
        .iter()
        .map(|&j| (fa[j] - mean).powi(2) + (fb[j] - mean).powi(2))
        .sum::<f64>()
        / (2.0 * n - 1.0);
    fab.iter()
        .map(|fi| {
            let v1 = rows.iter().map(|&j| fb[j] * (fi[j] - fa[j])).sum::<f64>() / n;
            let vt = rows.iter().map(|&j| (fa[j] - fi[j]).powi(2)).sum::<f64>() / (2.0 * n);
            (v1 / var, vt / var)
        })
        .collect()
}

/// Sobol' indices `[quantity][selected input]` from the outputs at
/// [`SaltelliDesign::points`] (None for a failed point), with `resamples` bootstrap
/// resamples (seeded) for intervals at `confidence` (e.g. 0.9). A row is used for a quantity
/// when its A, B and all A_B^(i) values are finite.
pub fn sobol_indices(
    design: &SaltelliDesign,
    outputs: &[Option<Vec<f64>>],
    quantities: usize,
    resamples: usize,
    confidence: f64,
    seed: u64,
) -> Vec<Vec<SobolIndex>> {
    let n = design.n;
    let value = |p: usize, q: usize| {
        outputs
            .get(p)
            .and_then(|o| o.as_ref())
            .and_then(|v| v.get(q).copied())
            .unwrap_or(f64::NAN)
    };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..quantities)
        .map(|q| {
            let fa: Vec<f64> = (0..n).map(|j| value(j, q)).collect();
            let fb: Vec<f64> = (0..n).map(|j| value(n + j, q)).collect();
            let fab: Vec<Vec<f64>> = (0..design.selected.len())
                .map(|s| (0..n).map(|j| value((2 + s) * n + j, q)).collect())
                .collect();
            let rows: Vec<usize> = (0..n)
                .filter(|&j| {
                    fa[j].is_finite() && fb[j].is_finite() && fab.iter().all(|f| f[j].is_finite())
                })
                .collect();
            let point = if rows.len() >= 2 {
                estimate(&fa, &fb, &fab, &rows)
            } else {
                vec![(f64::NAN, f64::NAN); fab.len()]
            };
            let mut boot = vec![(Vec::new(), Vec::new()); fab.len()];
            if rows.len() >= 2 {
                for _ in 0..resamples {
                    let pick: Vec<usize> = (0..rows.len())
                        .map(|_| rows[rng.random_range(0..rows.len())])
                        .collect();
                    for (s, (f, t)) in estimate(&fa, &fb, &fab, &pick).into_iter().enumerate() {
                        boot[s].0.push(f);
                        boot[s].1.push(t);
                    }
                }
            }
            let (lo, hi) = ((1.0 - confidence) / 2.0, (1.0 + confidence) / 2.0);
            let q_of = |x: &[f64], p: f64| super::ensemble::quantile(x, p);
            design
                .selected
                .iter()
                .zip(point)
                .zip(&boot)
                .map(|((&input, (first, total)), (bf, bt))| SobolIndex {
                    input,
                    first,
                    first_low: q_of(bf, lo),
                    first_high: q_of(bf, hi),
                    total,
                    total_low: q_of(bt, lo),
                    total_high: q_of(bt, hi),
                    rows: rows.len(),
                })
                .collect()
        })
        .collect()
}

/// The Ishigami function f = sin x1 + a sin² x2 + b x3⁴ sin x1 on [−π, π]³ (Ishigami &
/// Homma 1990) at a unit-cube point: the standard test of Sobol' index estimators.
pub fn ishigami(u: &[f64], a: f64, b: f64) -> f64 {
    let x: Vec<f64> = u
        .iter()
        .map(|v| std::f64::consts::PI * (2.0 * v - 1.0))
        .collect();
    x[0].sin() + a * x[1].sin().powi(2) + b * x[2].powi(4) * x[0].sin()
}

/// The input table of [`ishigami`]: x1, x2, x3 uniform on [−π, π].
pub fn ishigami_inputs() -> Vec<UncertainInput> {
    ["x1", "x2", "x3"]
        .map(|name| UncertainInput {
            name,
            target: InputTarget::EngineConstant {
                location: "Ishigami test function",
            },
            unit: "rad",
            nominal: 0.0,
            distribution: Distribution::Uniform {
                low: -std::f64::consts::PI,
                high: std::f64::consts::PI,
            },
            tag: "-",
            reasoning: "test function input, uniform on [-pi, pi]",
        })
        .to_vec()
}

/// The exact first-order and total indices of [`ishigami`] (Sobol' & Levitan 1999; Saltelli
/// et al. 2010 §4): `([S1, S2, S3], [ST1, ST2, ST3])`.
pub fn ishigami_exact(a: f64, b: f64) -> ([f64; 3], [f64; 3]) {
    let pi4 = std::f64::consts::PI.powi(4);
    let v1 = 0.5 * (1.0 + b * pi4 / 5.0).powi(2);
    let v2 = a * a / 8.0;
    let v13 = b * b * pi4 * pi4 * (1.0 / 18.0 - 1.0 / 50.0);
    let v = v1 + v2 + v13;
    ([v1 / v, v2 / v, 0.0], [(v1 + v13) / v, v2 / v, v13 / v])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A linear model y = Σ c_i u_i has every elementary effect equal to c_i: µ = µ* = c_i,
    /// σ = 0, for every trajectory.
    #[test]
    fn morris_recovers_linear_coefficients() {
        let c = [3.0, -1.0, 0.0, 0.5];
        let d = MorrisDesign::new(4, 12, 4, 5).unwrap();
        let outputs: Vec<Option<Vec<f64>>> = d
            .points()
            .iter()
            .map(|p| Some(vec![p.iter().zip(&c).map(|(x, ci)| x * ci).sum()]))
            .collect();
        for p in d.points() {
            assert!(p.iter().all(|v| (-1e-12..=1.0 + 1e-12).contains(v)));
        }
        let m = morris_indices(&d, &outputs, 1);
        for (i, ci) in c.iter().enumerate() {
            assert!((m[0][i].mu - ci).abs() < 1e-9);
            assert!((m[0][i].mu_star - ci.abs()).abs() < 1e-9);
            assert!(m[0][i].sigma.abs() < 1e-9);
            assert_eq!(m[0][i].effects, 12);
        }
    }

    /// A failed point removes the two steps that touch it, nothing else.
    #[test]
    fn morris_skips_failed_points() {
        let d = MorrisDesign::new(3, 10, 4, 1).unwrap();
        let mut outputs: Vec<Option<Vec<f64>>> =
            d.points().iter().map(|p| Some(vec![p[0]])).collect();
        outputs[1] = None;
        let m = morris_indices(&d, &outputs, 1);
        let total: usize = m[0].iter().map(|x| x.effects).sum();
        assert_eq!(total, 30 - 2);
    }

    #[test]
    fn ishigami_exact_values_are_the_published_ones() {
        let (s, t) = ishigami_exact(7.0, 0.1);
        let close = |a: f64, b: f64| (a - b).abs() < 5e-4;
        assert!(close(s[0], 0.3139) && close(s[1], 0.4424) && s[2] == 0.0);
        assert!(close(t[0], 0.5576) && close(t[1], 0.4424) && close(t[2], 0.2437));
    }
}
