//! The non-Hertzian non-steady contact of one site along the rail: its plan (grid, normal
//! and tangential solvers, smooth approach), one rolling step (Polonsky–Keer pressure,
//! transient tangential traction, Archard wear per element) and the exact-overlap deposit of
//! its wear on the rail.

use super::options::{PostOptions, step_elements_for};
use super::outcome::{PassageStats, TimeDomainError};
use crate::engine::contact::grid::Grid;
use crate::engine::contact::hertz::HertzContact;
use crate::engine::contact::normal::{Load, NormalOptions, NormalSolver};
use crate::engine::contact::tangential::{
    RollingState, TangentialOptions, TangentialSolution, TangentialSolver,
};
use crate::engine::contact::wear::{self as contact_wear, WearLaw};
use crate::engine::contact::{Creepage, Friction, Material};
use crate::engine::passage::state::SteadyContact;

/// The non-Hertzian non-steady contact of one site, planned once (plan once, solve many).
#[derive(Clone)]
pub(super) struct PostPlan {
    pub(super) grid: Grid,
    pub(super) normal: NormalSolver,
    pub(super) tangential: TangentialSolver,
    /// Quadratic (Hertzian) part of the gap, A x² + B y² [m].
    pub(super) gap0: Vec<f64>,
    /// Approach of the grid solution for N0 on the smooth gap [m] (the discrete counterpart of
    /// the Hertz approach; the simulated approach change is added to it).
    pub(super) approach0_m: f64,
    /// Rolling steps over the measured length and before it (material through the grid).
    pub(super) steps: usize,
    pub(super) pre_steps: usize,
    pub(super) step_m: f64,
}

/// Scratch and rolling state of one non-Hertzian contact along the rail (allocated once per
/// passage and contact).
pub(super) struct NonHertz {
    pub(super) gap: Vec<f64>,
    pub(super) p: Vec<f64>,
    pub(super) dz: Vec<f64>,
    pub(super) tsol: TangentialSolution,
    pub(super) state: RollingState,
    pub(super) warm: bool,
}

impl NonHertz {
    pub(super) fn new(g: &Grid) -> Self {
        NonHertz {
            gap: vec![0.0; g.len()],
            p: vec![0.0; g.len()],
            dz: vec![0.0; g.len()],
            tsol: TangentialSolution::default(),
            state: RollingState::at_rest(g),
            warm: false,
        }
    }

    /// One rolling step of the non-Hertzian contact with the wheel centre at `s_pos` (rail
    /// coordinate), motion m = (approach change, ξ, η), rolled `shift_m` since the last step:
    /// the gap is the Hertzian quadratic form minus the rail's irregularity under each element
    /// column (so the contact filter and the contact-point shift arise from the surfaces),
    /// the approach is the grid's smooth approach for N0 plus the simulated change;
    /// Polonsky–Keer for the pressure (warm start), the transient tangential step (traction
    /// carried over the shift), Archard wear per element from the slip velocity (if `wear`).
    /// Returns (N, Fx, Fy) on the wheel, or None when the wheel has lost contact.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn eval(
        &mut self,
        pp: &mut PostPlan,
        s_pos: f64,
        m: [f64; 3],
        shift_m: f64,
        z: Option<&[f64]>,
        dx: f64,
        friction: &Friction,
        v: f64,
        law: &WearLaw,
        wear: bool,
        stats: &mut PassageStats,
    ) -> Result<Option<[f64; 3]>, String> {
        let g = pp.grid;
        let (nx, ny) = (g.nx, g.ny);
        for jy in 0..ny {
            for ix in 0..nx {
                let r = match z {
                    Some(zr) => interp_periodic(zr, (s_pos + g.x(ix)) / dx),
                    None => 0.0,
                };
                self.gap[jy * nx + ix] = pp.gap0[jy * nx + ix] - r;
            }
        }
        stats.contact_steps += 1;
        let approach = pp.approach0_m + m[0];
        let hmin = self.gap.iter().copied().fold(f64::INFINITY, f64::min);
        if approach <= hmin || approach <= 0.0 {
            // Loss of contact: no traction carried over.
            self.state = RollingState::at_rest(&g);
            self.warm = false;
            if wear {
                stats.min_nonhertz_force_n = 0.0;
            }
            return Ok(None);
        }
        let ns = pp
            .normal
            .solve_into(&self.gap, Load::Approach(approach), &mut self.p, self.warm)
            .map_err(|e| e.to_string())?;
        self.warm = true;
        stats.normal_iterations += ns.iterations;
        stats.max_normal_residual = stats.max_normal_residual.max(ns.residual);
        let creep = Creepage {
            longitudinal: m[1].clamp(-1.0, 1.0),
            lateral: m[2].clamp(-1.0, 1.0),
            spin_per_m: 0.0,
        };
        pp.tangential
            .step_into(
                &self.p,
                &creep,
                friction,
                v,
                shift_m,
                &mut self.state,
                &mut self.tsol,
            )
            .map_err(|e| e.to_string())?;
        stats.tangential_iterations += self.tsol.iterations;
        stats.max_tangential_residual = stats.max_tangential_residual.max(self.tsol.residual);
        let nf = ns.normal_force_n;
        if wear {
            stats.min_nonhertz_force_n = stats.min_nonhertz_force_n.min(nf);
            stats.max_nonhertz_force_n = stats.max_nonhertz_force_n.max(nf);
            contact_wear::archard_depth(
                &self.p,
                &self.tsol.slip_velocity_m_s,
                shift_m / v,
                law,
                &mut self.dz,
            )
            .map_err(|e| e.to_string())?;
        }
        Ok(Some([nf, self.tsol.forces.fx_n, self.tsol.forces.fy_n]))
    }

    /// Deposits the wear of the last [`Self::eval`] (if `in_contact`): each element column's
    /// volume, averaged over the running band 2b0, spread over the `shift_m` of rail ending at
    /// the element's leading edge (depth · Δx/shift), so consecutive steps tile the rail.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn deposit(
        &self,
        g: &Grid,
        out: &mut [f64],
        dx: f64,
        s_pos: f64,
        shift_m: f64,
        b0: f64,
        in_contact: bool,
    ) {
        if !in_contact {
            return;
        }
        let seg = out.len() as f64 * dx;
        for ix in 0..g.nx {
            let c = (0..g.ny).map(|jy| self.dz[jy * g.nx + ix]).sum::<f64>() * g.dy_m / (2.0 * b0);
            if c == 0.0 {
                continue;
            }
            // The rail swept since the last step, ending at the element's leading edge: the
            // element's own area when the shift is one element, and successive intervals
            // tile the rail for any sequence of shifts.
            let hi = s_pos + g.x(ix) + 0.5 * g.dx_m;
            deposit_interval(out, dx, seg, hi - shift_m, hi, c * g.dx_m / shift_m);
        }
    }
}

/// Plans the non-Hertzian contact of one steady contact: grid half-widths 1.3 a0 × 1.3 b0
/// (room for the patch to grow with load and roughness: a ∝ N^(1/3), +10 % at +33 % load),
/// `grid.0 × grid.1` elements, the step length Δq = one element, adjusted so that an integer
/// number of steps covers the segment; the material passes the grid three times before the
/// measured pass (the transient solver's history, tangential.rs `steady_passes`), at most
/// `max_pre_m` (the run-in after the irregularity's fade-in).
pub(super) fn post_plan(
    st: &SteadyContact,
    grid: (usize, usize),
    segment_m: f64,
    max_pre_m: f64,
    opts: &PostOptions,
) -> Result<PostPlan, TimeDomainError> {
    let err = |e: crate::engine::contact::ContactError| TimeDomainError::Contact {
        step: 0,
        what: format!("planning the non-Hertzian contact: {e}"),
    };
    let (nx, ny) = grid;
    let k = opts.step_elements.unwrap_or_else(|| step_elements_for(nx));
    let target = k as f64 * 2.6 * st.a_m / nx as f64;
    let steps = (segment_m / target).round().max(1.0) as usize;
    let step_m = segment_m / steps as f64;
    let element_m = step_m / k as f64;
    let g = Grid::centred(nx, ny, 0.5 * nx as f64 * element_m, 1.3 * st.b_m).map_err(err)?;
    let hz = HertzContact::from_semi_axes(st.a_m, st.b_m, st.normal_force_n, &Material::STEEL)
        .map_err(err)?;
    let gap0 = g.quadratic_gap(hz.a1_per_m, hz.b1_per_m);
    // Tolerances for the rolling path ([`PostOptions`]; the reference path used 1e-7 on the
    // pressure and 1e-4 on the traction): both solves are warm-started from the previous
    // evaluation, so their errors are smooth along the rail; the level changes they cost
    // are measured in tests/growth_time_domain.rs.
    let mut normal = NormalSolver::plan(&g, &Material::STEEL)
        .and_then(|s| {
            s.with_options(NormalOptions {
                tolerance: opts.normal_tolerance,
                ..NormalOptions::default()
            })
        })
        .map_err(err)?;
    let smooth = normal
        .solve(&gap0, Load::Force(st.normal_force_n))
        .map_err(err)?;
    let tangential = TangentialSolver::plan(&g, &Material::STEEL)
        .and_then(|s| {
            s.with_options(TangentialOptions {
                tolerance: opts.tangential_tolerance,
                jacobi: opts.tangential_jacobi,
                ..TangentialOptions::default()
            })
        })
        .map_err(err)?;
    let pre_steps = (3 * nx)
        .div_ceil(k)
        .min((max_pre_m / step_m).floor() as usize);
    Ok(PostPlan {
        grid: g,
        normal,
        tangential,
        gap0,
        approach0_m: smooth.approach_m,
        steps,
        pre_steps,
        step_m,
    })
}

/// Adds a wear depth `depth_m` spread uniformly over the rail interval [lo, hi) to the
/// periodic sample record `out` (cells of width dx centred on the samples), by exact overlap:
/// sample depth += depth · overlap / dx (the volume per width is conserved).
pub(super) fn deposit_interval(out: &mut [f64], dx: f64, seg: f64, lo: f64, hi: f64, depth_m: f64) {
    let n = out.len() as i64;
    let len = hi - lo;
    let lo = lo.rem_euclid(seg);
    let hi = lo + len;
    // Cell c covers [(c − ½) dx, (c + ½) dx).
    let c0 = (lo / dx + 0.5).floor() as i64;
    let c1 = (hi / dx + 0.5).floor() as i64;
    for c in c0..=c1 {
        let a = ((c as f64 - 0.5) * dx).max(lo);
        let b = ((c as f64 + 0.5) * dx).min(hi);
        if b > a {
            out[c.rem_euclid(n) as usize] += depth_m * (b - a) / dx;
        }
    }
}

/// Linear interpolation of a periodic record at fractional index `u`.
pub(super) fn interp_periodic(z: &[f64], u: f64) -> f64 {
    let n = z.len() as i64;
    let i0 = u.floor();
    let fr = u - i0;
    let i0 = (i0 as i64).rem_euclid(n) as usize;
    z[i0] * (1.0 - fr) + z[(i0 + 1) % n as usize] * fr
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Overlap deposition tiles the rail: intervals of any length stepping by their own
    /// length over a whole period give a uniform record (to 1e-12 relative), and the volume
    /// is conserved.
    #[test]
    fn overlap_deposit_is_uniform() {
        let (n, dx) = (64, 5e-4);
        let seg = n as f64 * dx;
        for step in [0.37e-3, 0.5e-3, 1.13e-3] {
            let steps = (seg / step).round() as usize;
            let q = seg / steps as f64;
            let mut out = vec![0.0; n];
            for k in 0..steps {
                let lo = 0.123e-3 + k as f64 * q - 0.01;
                deposit_interval(&mut out, dx, seg, lo, lo + q, 1.0);
            }
            let want = steps as f64 * q / seg;
            for x in &out {
                assert!(
                    (x - want).abs() < 1e-12 * want,
                    "{x} vs {want} (step {step})"
                );
            }
        }
    }
}
