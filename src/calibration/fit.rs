//! Fitting machinery: the observed-cell design, whitening with a banded inter-band correlation,
//! bounded Levenberg–Marquardt with finite-difference Jacobians, and small statistics helpers.
//!
//! Owns: `r̃ = Σ^{-1/2}(f − y)` (CALIBRATION.md §5.3/§5.6 notation), the base priors as extra
//! residual rows, and fit diagnostics returned as data. Must not: do IO or name effects.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::surrogate::{BASE_PRIORS, BaseParams, EffectId, EffectParams, ModelParams, Surrogate};

/// Observed cells of a campaign and their total uncertainty.
#[derive(Debug, Clone)]
pub struct Design {
    pub days: Vec<f64>,
    pub nb: usize,
    /// (day index, band index) of each observed cell, day-major, bands ascending.
    pub cells: Vec<(usize, usize)>,
    pub y: Vec<f64>,
    /// σ_tot = sqrt(σ_meas² + σ_floor²) [dB].
    pub sigma: Vec<f64>,
    /// Correlation between adjacent bands of a day (AR(1)), [0, 0.9].
    pub rho: f64,
    /// Index of the previous-band cell of the same day, for the AR(1) whitening.
    prev: Vec<Option<usize>>,
}

impl Design {
    pub fn new(
        days: Vec<f64>,
        nb: usize,
        cells: Vec<(usize, usize)>,
        y: Vec<f64>,
        sigma: Vec<f64>,
        rho: f64,
    ) -> Design {
        let mut prev = vec![None; cells.len()];
        for i in 1..cells.len() {
            let (k0, b0) = cells[i - 1];
            let (k, b) = cells[i];
            if k0 == k && b0 + 1 == b {
                prev[i] = Some(i - 1);
            }
        }
        Design {
            days,
            nb,
            cells,
            y,
            sigma,
            rho,
            prev,
        }
    }

    pub fn n(&self) -> usize {
        self.cells.len()
    }

    /// Σ^{-1/2} applied to a cell vector (AR(1) across adjacent bands of one day).
    pub fn whiten(&self, r: &[f64]) -> Vec<f64> {
        let s = (1.0 - self.rho * self.rho).sqrt();
        (0..r.len())
            .map(|i| match self.prev[i] {
                Some(j) => (r[i] / self.sigma[i] - self.rho * r[j] / self.sigma[j]) / s,
                None => r[i] / self.sigma[i],
            })
            .collect()
    }

    /// Σ^{1/2} applied to iid standard normals (noise with the design's correlation).
    pub fn colour(&self, xi: &[f64]) -> Vec<f64> {
        let s = (1.0 - self.rho * self.rho).sqrt();
        let mut e = vec![0.0; xi.len()];
        for i in 0..xi.len() {
            let std = match self.prev[i] {
                Some(j) => self.rho * e[j] / self.sigma[j] + s * xi[i],
                None => xi[i],
            };
            e[i] = std * self.sigma[i];
        }
        e
    }

    /// Subset of the design with only the given day indices (forward validation).
    pub fn subset_days(&self, keep: &[usize]) -> (Design, Vec<usize>) {
        let idx: Vec<usize> = (0..self.n())
            .filter(|&i| keep.contains(&self.cells[i].0))
            .collect();
        let d = Design::new(
            self.days.clone(),
            self.nb,
            idx.iter().map(|&i| self.cells[i]).collect(),
            idx.iter().map(|&i| self.y[i]).collect(),
            idx.iter().map(|&i| self.sigma[i]).collect(),
            self.rho,
        );
        (d, idx)
    }
}

/// Which parameters a model fits: base θ, initial levels, and a set of active effects. Other
/// effect slots stay at `fixed`.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelSpec {
    pub active: Vec<EffectId>,
    pub fixed: EffectParams,
}

/// Parameter vector layout: [L0 (nb), ln_wear, ln_friction, ln_traffic, active effects...].
pub fn unpack(spec: &ModelSpec, nb: usize, x: &[f64]) -> ModelParams {
    let mut effects = spec.fixed;
    for (i, e) in spec.active.iter().enumerate() {
        effects[e.slot()] = x[nb + 3 + i];
    }
    ModelParams {
        l0_db: x[..nb].to_vec(),
        base: BaseParams {
            ln_wear: x[nb],
            ln_friction: x[nb + 1],
            ln_traffic: x[nb + 2],
        },
        effects,
    }
}

pub fn pack(spec: &ModelSpec, p: &ModelParams) -> Vec<f64> {
    let mut x = p.l0_db.clone();
    x.extend([p.base.ln_wear, p.base.ln_friction, p.base.ln_traffic]);
    for e in &spec.active {
        x.push(p.effects[e.slot()]);
    }
    x
}

fn bounds(spec: &ModelSpec, nb: usize) -> (Vec<f64>, Vec<f64>) {
    let mut lo = vec![-100.0; nb];
    let mut hi = vec![100.0; nb];
    lo.extend([-5.0; 3]);
    hi.extend([5.0; 3]);
    for e in &spec.active {
        lo.push(e.spec().param.lo);
        hi.push(e.spec().param.hi);
    }
    (lo, hi)
}

/// Result of one fit (non-convergence is data, not an error).
#[derive(Debug, Clone, Serialize)]
pub struct FitResult {
    #[serde(skip)]
    pub x: Vec<f64>,
    /// χ² including the prior rows.
    pub chi2: f64,
    /// χ² of the data rows only.
    pub chi2_data: f64,
    pub iterations: usize,
    pub converged: bool,
    pub evaluations: usize,
}

/// A fitting problem: the surrogate, the design and the model spec.
pub struct Problem<'a> {
    pub surrogate: &'a Surrogate,
    pub design: &'a Design,
    pub spec: ModelSpec,
}

impl Problem<'_> {
    /// Predictions at the observed cells.
    pub fn predict(&self, x: &[f64]) -> Vec<f64> {
        let p = unpack(&self.spec, self.design.nb, x);
        let l = self.surrogate.levels(&p, &self.design.days);
        self.design.cells.iter().map(|&(k, b)| l[k][b]).collect()
    }

    /// All band levels at all days.
    pub fn predict_all(&self, x: &[f64]) -> Vec<Vec<f64>> {
        self.surrogate
            .levels(&unpack(&self.spec, self.design.nb, x), &self.design.days)
    }

    /// Whitened residual and prior rows.
    pub fn residual_from_pred(&self, x: &[f64], pred: &[f64]) -> Vec<f64> {
        let nb = self.design.nb;
        let d: Vec<f64> = pred
            .iter()
            .zip(&self.design.y)
            .map(|(f, y)| f - y)
            .collect();
        let mut r = self.design.whiten(&d);
        for (i, pr) in BASE_PRIORS.iter().enumerate() {
            r.push((x[nb + i] - pr.mean) / pr.sd);
        }
        r
    }

    pub fn residual(&self, x: &[f64]) -> Vec<f64> {
        self.residual_from_pred(x, &self.predict(x))
    }

    /// Forward-difference Jacobian of the whitened residual (m × p). The initial levels are
    /// band-separable, so one perturbation gives all their columns.
    pub fn jacobian(&self, x: &[f64], pred0: &[f64], evals: &mut usize) -> DMatrix<f64> {
        let nb = self.design.nb;
        let n = self.design.n();
        let m = n + BASE_PRIORS.len();
        let p = x.len();
        let (lo, hi) = bounds(&self.spec, nb);
        let mut j = DMatrix::<f64>::zeros(m, p);
        // L0 block.
        let h0 = 1e-3;
        let mut xp = x.to_vec();
        for v in xp.iter_mut().take(nb) {
            *v += h0;
        }
        let fp = self.predict(&xp);
        *evals += 1;
        let mut cols = vec![vec![0.0; n]; nb];
        for (i, &(_, b)) in self.design.cells.iter().enumerate() {
            cols[b][i] = (fp[i] - pred0[i]) / h0;
        }
        for (b, col) in cols.iter().enumerate() {
            let w = self.design.whiten(col);
            for i in 0..n {
                j[(i, b)] = w[i];
            }
        }
        for c in nb..p {
            let range = hi[c] - lo[c];
            let mut h = if c < nb + 3 { 1e-4 } else { 1e-4 * range };
            if x[c] + h > hi[c] {
                h = -h;
            }
            let mut xp = x.to_vec();
            xp[c] += h;
            let fp = self.predict(&xp);
            *evals += 1;
            let col: Vec<f64> = fp.iter().zip(pred0).map(|(a, b)| (a - b) / h).collect();
            let w = self.design.whiten(&col);
            for i in 0..n {
                j[(i, c)] = w[i];
            }
            if c < nb + 3 {
                j[(n + c - nb, c)] = 1.0 / BASE_PRIORS[c - nb].sd;
            }
        }
        j
    }

    /// Bounded Levenberg–Marquardt from `x0` (iteration cap `max_iter`).
    pub fn fit(&self, x0: &[f64], max_iter: usize) -> FitResult {
        let nb = self.design.nb;
        let n = self.design.n();
        let (lo, hi) = bounds(&self.spec, nb);
        let mut x: Vec<f64> = x0
            .iter()
            .zip(lo.iter().zip(&hi))
            .map(|(v, (l, h))| v.clamp(*l, *h))
            .collect();
        let mut evals = 1;
        let mut pred = self.predict(&x);
        let mut r = self.residual_from_pred(&x, &pred);
        let mut cost: f64 = r.iter().map(|v| v * v).sum();
        let mut lambda = 1e-3;
        let mut converged = false;
        let mut it = 0;
        while it < max_iter {
            it += 1;
            let j = self.jacobian(&x, &pred, &mut evals);
            let jt = j.transpose();
            let jtj = &jt * &j;
            let g = &jt * DVector::from_vec(r.clone());
            let mut improved = false;
            for _ in 0..12 {
                let mut a = jtj.clone();
                for d in 0..a.nrows() {
                    a[(d, d)] += lambda * (jtj[(d, d)] + 1e-9);
                }
                let Some(ch) = a.cholesky() else {
                    lambda *= 10.0;
                    continue;
                };
                let step = ch.solve(&(-&g));
                let xn: Vec<f64> = (0..x.len())
                    .map(|i| (x[i] + step[i]).clamp(lo[i], hi[i]))
                    .collect();
                let pn = self.predict(&xn);
                evals += 1;
                let rn = self.residual_from_pred(&xn, &pn);
                let cn: f64 = rn.iter().map(|v| v * v).sum();
                if cn.is_finite() && cn < cost {
                    let rel = (cost - cn) / cost.max(1e-300);
                    let dx = xn
                        .iter()
                        .zip(&x)
                        .map(|(a, b)| (a - b).abs())
                        .fold(0.0, f64::max);
                    x = xn;
                    pred = pn;
                    r = rn;
                    cost = cn;
                    lambda = (lambda * 0.3).max(1e-9);
                    improved = true;
                    if rel < 1e-9 || dx < 1e-7 {
                        converged = true;
                    }
                    break;
                }
                lambda *= 10.0;
            }
            if !improved {
                // No descent possible: at a (bounded) minimum to working precision.
                converged = true;
            }
            if converged {
                break;
            }
        }
        let chi2_data = r[..n].iter().map(|v| v * v).sum();
        FitResult {
            x,
            chi2: cost,
            chi2_data,
            iterations: it,
            converged,
            evaluations: evals,
        }
    }
}

/// Orthonormal basis of the column space of `a` (thin QR).
pub fn orth_basis(a: &DMatrix<f64>) -> DMatrix<f64> {
    a.clone().qr().q()
}

/// `P·b` with `P = I − QQᵀ`.
pub fn project_out(q: &DMatrix<f64>, b: &[f64]) -> Vec<f64> {
    let v = DVector::from_column_slice(b);
    let c = q.transpose() * &v;
    let r = v - q * c;
    r.iter().copied().collect()
}

pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

pub fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

/// Standard normal CDF (Abramowitz & Stegun 7.1.26 erfc with |ε| < 1.5e-7).
pub fn normal_cdf(x: f64) -> f64 {
    let z = x.abs() / std::f64::consts::SQRT_2;
    let t = 1.0 / (1.0 + 0.327_591_1 * z);
    let poly = t
        * (0.254_829_592
            + t * (-0.284_496_736
                + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
    let erfc = poly * (-z * z).exp();
    if x >= 0.0 {
        1.0 - 0.5 * erfc
    } else {
        0.5 * erfc
    }
}

/// Benjamini–Hochberg: which of the p-values are discoveries at FDR q.
pub fn benjamini_hochberg(p: &[f64], q: f64) -> Vec<bool> {
    let mut idx: Vec<usize> = (0..p.len()).collect();
    idx.sort_by(|&a, &b| p[a].total_cmp(&p[b]).then(a.cmp(&b)));
    let m = p.len() as f64;
    let mut kmax = 0;
    for (rank, &i) in idx.iter().enumerate() {
        if p[i] <= q * (rank + 1) as f64 / m {
            kmax = rank + 1;
        }
    }
    let mut out = vec![false; p.len()];
    for &i in idx.iter().take(kmax) {
        out[i] = true;
    }
    out
}

/// Standard normals from a ChaCha stream (Box–Muller; deterministic).
pub struct Normals {
    rng: rand_chacha::ChaCha8Rng,
    spare: Option<f64>,
}

impl Normals {
    pub fn new(seed: u64) -> Normals {
        use rand_chacha::rand_core::SeedableRng;
        Normals {
            rng: rand_chacha::ChaCha8Rng::seed_from_u64(seed),
            spare: None,
        }
    }

    pub fn uniform(&mut self) -> f64 {
        use rand_chacha::rand_core::Rng;
        ((self.rng.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    pub fn normal(&mut self) -> f64 {
        if let Some(s) = self.spare.take() {
            return s;
        }
        let u1 = self.uniform();
        let u2 = self.uniform();
        let r = (-2.0 * u1.ln()).sqrt();
        let t = 2.0 * std::f64::consts::PI * u2;
        self.spare = Some(r * t.sin());
        r * t.cos()
    }

    pub fn vec(&mut self, n: usize) -> Vec<f64> {
        (0..n).map(|_| self.normal()).collect()
    }

    /// Student-t with ν dof scaled to unit variance.
    pub fn student_t_unit(&mut self, nu: f64) -> f64 {
        let z = self.normal();
        let k = nu.round().max(3.0) as usize;
        let chi2: f64 = (0..k).map(|_| self.normal().powi(2)).sum();
        z / (chi2 / k as f64).sqrt() * ((k as f64 - 2.0) / k as f64).sqrt()
    }

    pub fn below(&mut self, n: usize) -> usize {
        ((self.uniform() * n as f64) as usize).min(n.saturating_sub(1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn whitening_inverts_colouring() {
        // Σ^{-1/2} Σ^{1/2} ξ = ξ exactly for the AR(1) factor pair (tolerance 1e-12).
        let cells: Vec<(usize, usize)> = (0..2)
            .flat_map(|k| (0..5).map(move |b| (k, b)))
            .filter(|c| *c != (1, 2))
            .collect();
        let n = cells.len();
        let d = Design::new(
            vec![0.0, 1.0],
            5,
            cells,
            vec![0.0; n],
            (0..n).map(|i| 1.0 + 0.1 * i as f64).collect(),
            0.3,
        );
        let xi: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).sin()).collect();
        let back = d.whiten(&d.colour(&xi));
        for i in 0..n {
            assert!(
                (back[i] - xi[i]).abs() < 1e-12,
                "cell {i}: {} vs {}",
                back[i],
                xi[i]
            );
        }
    }

    #[test]
    fn normal_cdf_matches_table() {
        // Reference: Φ(1.959964) = 0.975, Φ(-2.326348) = 0.01 (tolerance 2e-7, A&S 7.1.26).
        assert!((normal_cdf(1.959964) - 0.975).abs() < 2e-7);
        assert!((normal_cdf(-2.326348) - 0.01).abs() < 2e-7);
    }

    #[test]
    fn bh_step_up() {
        // Worked example: p = [0.01, 0.04, 0.03, 0.2], q = 0.1, m = 4: thresholds 0.025, 0.05,
        // 0.075, 0.1 → ranks 1..3 are discoveries.
        assert_eq!(
            benjamini_hochberg(&[0.01, 0.04, 0.03, 0.2], 0.1),
            vec![true, true, true, false]
        );
    }
}
