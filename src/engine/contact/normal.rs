//! Non-Hertzian normal contact on a grid: pressures from an arbitrary undeformed gap.
//!
//! Owns the constrained conjugate-gradient solver of Polonsky & Keer, "A numerical method for
//! solving rough contact problems based on the multi-level multi-summation and conjugate
//! gradient techniques", *Wear* 231 (1999) 206–219 (their algorithm of §3, with the
//! load-balance step for force control), with the influence matrix applied by FFT
//! ([`super::influence`]). Must not: do IO, allocate per iteration, or loop without a cap.
//!
//! The displacement `u = C p` is carried from one iteration to the next,
//! `u ← s·(u − τ C t + C c)`, where `C t` is the product the CG step needs anyway, `c` the part
//! of the pressure change not along −τ t (elements clipped to zero or re-entering; its product
//! is skipped when it is zero, i.e. once the contact set has settled) and `s` the load-balance
//! scaling: one FFT product per iteration instead of Polonsky–Keer's two.
//!
//! Problem (Kalker 1990 §5.3): find `p ≥ 0` with deformed gap `e = h + C p − δ ≥ 0`, `p·e = 0`,
//! and either `Σ p ΔA = N` (force control, δ unknown) or δ given (approach control).

use super::grid::Grid;
use super::influence::NormalInfluence;
use super::{ContactError, Material, check_range};

/// Prescribed normal load.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Load {
    /// Total normal force [N], (0, 1e7].
    Force(f64),
    /// Approach of distant points δ [m], (0, 0.1]; the gap is penetrated where `h < δ`.
    Approach(f64),
}

/// Solver controls. Defaults: relative tolerance 1e-9 on the pressure change (Polonsky &
/// Keer use 1e-10 on their ε; 1e-9 gives forces to better than 1e-7), cap 1000 iterations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NormalOptions {
    pub tolerance: f64,
    pub max_iterations: usize,
}

impl Default for NormalOptions {
    fn default() -> Self {
        NormalOptions {
            tolerance: 1e-9,
            max_iterations: 1000,
        }
    }
}

/// Result of one normal solve.
#[derive(Debug, Clone, PartialEq)]
pub struct NormalSolution {
    /// Pressure per element [Pa] (x fastest).
    pub pressure_pa: Vec<f64>,
    /// Normal force Σ p ΔA [N].
    pub normal_force_n: f64,
    /// Approach δ [m].
    pub approach_m: f64,
    /// Maximum element pressure [Pa].
    pub p_max_pa: f64,
    /// Contact area (elements with p > 0) [m²].
    pub contact_area_m2: f64,
    /// Iterations used.
    pub iterations: usize,
    /// Final relative pressure change.
    pub residual: f64,
}

/// Planned normal solver: influence FFT built once per grid and material; holds scratch.
#[derive(Debug, Clone)]
pub struct NormalSolver {
    grid: Grid,
    influence: NormalInfluence,
    options: NormalOptions,
    u: Vec<f64>,
    g: Vec<f64>,
    t: Vec<f64>,
    r: Vec<f64>,
}

impl NormalSolver {
    /// Plans the solver (kernel spectrum and FFT) for `grid` and `material`.
    pub fn plan(grid: &Grid, material: &Material) -> Result<NormalSolver, ContactError> {
        material.validate()?;
        let grid = Grid::new(grid.nx, grid.ny, grid.dx_m, grid.dy_m, grid.x0_m, grid.y0_m)?;
        let n = grid.len();
        Ok(NormalSolver {
            grid,
            influence: NormalInfluence::plan(&grid, material),
            options: NormalOptions::default(),
            u: vec![0.0; n],
            g: vec![0.0; n],
            t: vec![0.0; n],
            r: vec![0.0; n],
        })
    }

    /// Replaces the solver controls (validated: tolerance in [1e-14, 1e-2], cap in [1, 1e6]).
    pub fn with_options(mut self, options: NormalOptions) -> Result<Self, ContactError> {
        check_range("normal.tolerance", options.tolerance, 1e-14, 1e-2)?;
        if options.max_iterations == 0 || options.max_iterations > 1_000_000 {
            return Err(ContactError::GridSize {
                field: "normal.max_iterations",
                value: options.max_iterations,
                min: 1,
                max: 1_000_000,
            });
        }
        self.options = options;
        Ok(self)
    }

    /// The grid this solver was planned for.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// Solves for the gap `gap_m` (undeformed separation at element centres) and the load.
    pub fn solve(&mut self, gap_m: &[f64], load: Load) -> Result<NormalSolution, ContactError> {
        let mut p = vec![0.0; self.grid.len()];
        let info = self.solve_into(gap_m, load, &mut p, false)?;
        Ok(NormalSolution {
            pressure_pa: p,
            ..info
        })
    }

    /// Solves into `pressure_pa`; with `warm_start` its content is the initial guess (e.g.
    /// the previous position along the rail). The returned solution's `pressure_pa` is empty
    /// (the pressures are in the buffer), so the hot path does not allocate.
    pub fn solve_into(
        &mut self,
        gap_m: &[f64],
        load: Load,
        pressure_pa: &mut [f64],
        warm_start: bool,
    ) -> Result<NormalSolution, ContactError> {
        let n = self.grid.len();
        for (field, len) in [("gap_m", gap_m.len()), ("pressure_pa", pressure_pa.len())] {
            if len != n {
                return Err(ContactError::LengthMismatch {
                    field,
                    len,
                    expected: n,
                });
            }
        }
        for &h in gap_m {
            if !h.is_finite() {
                return Err(ContactError::NotFinite {
                    field: "gap_m",
                    value: h,
                });
            }
        }
        let area = self.grid.element_area_m2();
        let (force_control, target, delta_given) = match load {
            Load::Force(f) => {
                check_range("normal_force_n", f, 1e-9, 1e7)?;
                (true, f, 0.0)
            }
            Load::Approach(d) => {
                check_range("approach_m", d, 1e-15, 0.1)?;
                (false, 0.0, d)
            }
        };
        let p = pressure_pa;
        let hmin = gap_m.iter().cloned().fold(f64::INFINITY, f64::min);
        if !force_control && hmin >= delta_given {
            return Err(ContactError::NoContact {
                reason: "the prescribed approach does not close the gap anywhere on the grid",
            });
        }
        // Initial guess: warm start, else uniform over the interpenetrated (or lowest-gap) part.
        let warm_ok = warm_start
            && p.iter().all(|v| v.is_finite() && *v >= 0.0)
            && p.iter().any(|v| *v > 0.0);
        if !warm_ok {
            // Guess: a paraboloid-like pressure over the lowest ~1/8 of the elements (at least
            // 9), so that the first conjugate direction is not degenerate.
            let level = if force_control {
                let mut sorted: Vec<f64> = gap_m.to_vec();
                let k = (n / 8).max(9).min(n - 1);
                sorted.select_nth_unstable_by(k, f64::total_cmp);
                sorted[k]
            } else {
                delta_given
            };
            for (pi, &h) in p.iter_mut().zip(gap_m) {
                *pi = (level - h).max(0.0).sqrt();
            }
            if p.iter().all(|v| *v == 0.0) {
                for (pi, &h) in p.iter_mut().zip(gap_m) {
                    *pi = if h <= level { 1.0 } else { 0.0 };
                }
            }
            let sum: f64 = p.iter().sum();
            let scale = if force_control {
                target / (sum * area)
            } else {
                // Flat punch estimate: mean overlap over the self-influence.
                (delta_given - hmin) / self.influence.diagonal_m_per_pa.max(1e-300) * 0.1
                    / p.iter().cloned().fold(0.0, f64::max).max(1e-300)
            };
            p.iter_mut().for_each(|v| *v *= scale);
        } else if force_control {
            let f: f64 = p.iter().sum::<f64>() * area;
            p.iter_mut().for_each(|v| *v *= target / f);
        }

        let (u, g, t, r) = (&mut self.u, &mut self.g, &mut self.t, &mut self.r);
        let mut g_old = 1.0;
        let mut delta_cg = 0.0; // Polonsky–Keer δ: 0 restarts the conjugate direction
        t.fill(0.0);
        let mut residual = f64::INFINITY;
        let mut approach = delta_given;
        // u = C p is computed once, then carried (module doc): one FFT product
        // per iteration once the contact set is settled, two while it changes. A full product
        // every 50 iterations bounds the round-off drift.
        self.influence.apply(p, u);
        for iter in 1..=self.options.max_iterations {
            if iter % 50 == 0 {
                self.influence.apply(p, u);
            }
            // Gap residual in the current contact set.
            let mut sum = 0.0;
            let mut count = 0usize;
            for k in 0..n {
                g[k] = u[k] + gap_m[k] - delta_given;
                if p[k] > 0.0 {
                    sum += g[k];
                    count += 1;
                }
            }
            if count == 0 {
                return Err(ContactError::NoContact {
                    reason: "the pressure vanished everywhere during the iteration",
                });
            }
            let gbar = if force_control {
                sum / count as f64
            } else {
                0.0
            };
            let mut gsum = 0.0;
            for k in 0..n {
                if p[k] > 0.0 {
                    g[k] -= gbar;
                    gsum += g[k] * g[k];
                }
            }
            if force_control {
                approach = gbar;
            }
            for k in 0..n {
                t[k] = if p[k] > 0.0 {
                    g[k] + delta_cg * (gsum / g_old) * t[k]
                } else {
                    0.0
                };
            }
            g_old = gsum.max(1e-300);
            self.influence.apply(t, r);
            let mut rsum = 0.0;
            for k in 0..n {
                if p[k] > 0.0 {
                    rsum += r[k];
                }
            }
            let rbar = if force_control {
                rsum / count as f64
            } else {
                0.0
            };
            let (mut num, mut den) = (0.0, 0.0);
            for k in 0..n {
                if p[k] > 0.0 {
                    num += g[k] * t[k];
                    den += (r[k] - rbar) * t[k];
                }
            }
            let tau = if den > 0.0 { num / den } else { 0.0 };
            let mut change = 0.0;
            let mut total = 0.0;
            let mut entered = false;
            let mut corrected = false;
            for k in 0..n {
                let old = p[k];
                if old > 0.0 {
                    p[k] = (old - tau * t[k]).max(0.0);
                } else {
                    // Out of contact but interpenetrating: re-enters (Polonsky–Keer step 7).
                    let gk = g[k] - gbar;
                    if gk < 0.0 {
                        p[k] = -tau * gk;
                        entered = true;
                    }
                }
                change += (p[k] - old).abs();
                total += old;
                // Part of the change not along −τ t (clipped or re-entered elements); g is
                // not read again in this iteration.
                g[k] = (p[k] - old) + tau * t[k];
                if g[k] != 0.0 {
                    corrected = true;
                }
            }
            delta_cg = if entered { 0.0 } else { 1.0 };
            // u ← u − τ C t + C (correction).
            for k in 0..n {
                u[k] -= tau * r[k];
            }
            if corrected {
                self.influence.apply(g, r);
                for k in 0..n {
                    u[k] += r[k];
                }
            }
            if force_control {
                let f: f64 = p.iter().sum::<f64>() * area;
                if f <= 0.0 {
                    return Err(ContactError::NoContact {
                        reason: "the pressure vanished everywhere during the iteration",
                    });
                }
                let scale = target / f;
                p.iter_mut().for_each(|v| *v *= scale);
                u.iter_mut().for_each(|v| *v *= scale);
            }
            residual = change / total.max(1e-300);
            // Converged when the pressure no longer changes *and* the gap closes in the
            // contact set (rms gap below 1e3·tol of the largest displacement).
            let umax = u.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            let gap_ok = (gsum / count as f64).sqrt() <= 1e3 * self.options.tolerance * umax;
            if residual < self.options.tolerance && gap_ok && iter > 1 {
                let force: f64 = p.iter().sum::<f64>() * area;
                let contact = p.iter().filter(|v| **v > 0.0).count() as f64 * area;
                return Ok(NormalSolution {
                    pressure_pa: Vec::new(),
                    normal_force_n: force,
                    approach_m: approach,
                    p_max_pa: p.iter().cloned().fold(0.0, f64::max),
                    contact_area_m2: contact,
                    iterations: iter,
                    residual,
                });
            }
        }
        Err(ContactError::NotConverged {
            solver: "normal (Polonsky–Keer CG)",
            iterations: self.options.max_iterations,
            residual,
        })
    }
}
