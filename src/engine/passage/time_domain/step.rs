//! One passage in the time domain: the time loop, the implicit (Newton) contact update with
//! its finite-difference Jacobian, the wear deposition of the online law and the wear per
//! rail.

// The Newton update walks the 3×3 blocks of the contact Jacobian by index; iterator zips
// would hide which force component belongs to which displacement.
#![allow(clippy::needless_range_loop)]

use super::dense::{idx, solve_dense};
use super::law::{LawOut, contact_friction, creep_force, wear_depth};
use super::nonhertz::{NonHertz, interp_periodic};
use super::outcome::{PassageStats, PassageWear, TimeDomainError};
use super::plan::{TimeDomainPassage, err_s};
use super::post::PostJob;
use crate::engine::passage::laws::FLANGE_STIFFNESS_N_M;
use crate::engine::rail::Rail;
use crate::engine::structure::{RailLoad, RailMotion, WheelLoad};
use crate::engine::track::{RailPoint, TrackDirection};

/// Newton iteration cap per time step; 2–4 iterations are typical (tested).
pub const MAX_NEWTON: usize = 30;
/// Newton tolerance on the force residual, relative to the steady wheel load.
const NEWTON_TOL: f64 = 1e-9;
/// A chord step (the Newton update with the last Jacobian I − L'S, built at most one rail
/// flexibility refresh ago, i.e. ≤ 1/64 bay of travel) must cut the force residual by this
/// factor, else the Jacobian is rebuilt and the step continues as Newton's method. The
/// converged forces meet the same tolerance [`NEWTON_TOL`] either way; the chord steps save
/// the six law evaluations per contact of each finite-difference Jacobian, whose creep-law
/// calls dominate the time loop. Measured: see [`TimeDomainPassage::set_jacobian_reuse`].
const JACOBIAN_CONTRACTION: f64 = 0.1;

/// How often a passage asks its caller whether to go on: every this many time steps (a
/// few ms of work at 15 µs per step) and every this many non-Hertzian evaluations.
const ASK_EVERY_STEPS: usize = 2048;

/// The state of the time loop of one passage: the seen irregularity, the motion and forces
/// of the last step, the implicit update's matrices and the wear deposits (allocated once
/// per passage).
struct LoopState {
    /// Irregularity seen by each site (filtered over its patch) and its slope.
    seen: Vec<Vec<f64>>,
    slope: Vec<Vec<f64>>,
    /// Per-site raw wear deposits of the online law [m per passage].
    deposit: Vec<Vec<f64>>,
    f_prev: Vec<f64>,
    v_prev: Vec<[f64; 3]>,
    lag: Vec<[f64; 2]>,
    pts: Vec<RailPoint>,
    rail_mot: Vec<RailMotion>,
    pred: Vec<f64>,
    d0: Vec<f64>,
    r_seen: Vec<f64>,
    s_c: Vec<f64>,
    in_window: Vec<bool>,
    smat: Vec<f64>,
    s_rail: Vec<f64>,
    s_rail_at: f64,
    f: Vec<f64>,
    outs: Vec<LawOut>,
    jac: Vec<f64>,
    /// The last Newton Jacobian (for chord steps), whether it still contracts, and whether
    /// it was built since the rail step flexibility was last refreshed (S changed).
    jac_keep: Vec<f64>,
    jac_ok: bool,
    jac_fresh_at_refresh: bool,
    rhs: Vec<f64>,
    /// Simulated motion per site and step for the post-processing: (approach change d_z,
    /// ξ, η) at the end of each step.
    record: Vec<Vec<[f64; 3]>>,
    /// Online non-Hertzian contact: one rolling state per site, the next evaluation
    /// position (relative to x_ref), the last one, and the wear it deposits.
    nh: Vec<NonHertz>,
    next_eval: Vec<f64>,
    last_eval: Vec<f64>,
    nh_wear: Vec<Vec<f64>>,
    rail_loads: Vec<RailLoad>,
    wheel_loads: Vec<WheelLoad>,
    stats: PassageStats,
}

impl TimeDomainPassage {
    /// [`Self::run`], asking `keep_going(fraction done)` every few milliseconds of work; a
    /// `false` ends the passage with [`TimeDomainError::Stopped`] (cancellation of a job
    /// must not wait for a passage that can take minutes on a fine contact grid).
    pub fn run_with(
        &mut self,
        z: &[(Rail, &[f64])],
        keep_going: &mut dyn FnMut(f64) -> bool,
    ) -> Result<PassageWear, TimeDomainError> {
        let n = self.n_samples;
        for (rail, zr) in z {
            if zr.len() != n {
                return Err(TimeDomainError::Length {
                    rail: *rail,
                    got: zr.len(),
                    want: n,
                });
            }
        }
        let max_off = self.sites.iter().map(|s| s.offset_steps).max().unwrap_or(0);
        let total = self.run_in_steps + n * self.steps_per_sample + max_off;
        let mut st = self.loop_state(z, total);
        self.system.reset();
        // Post-processing workers beside the time loop (pipelined; `threads` > 1).
        let mut post_job = if st.record.is_empty() {
            None
        } else {
            self.start_post(z, total)
        };
        self.correction.iter_mut().for_each(|c| *c = [0.0; 3]);
        let time_share = if self.post.is_some() { 0.5 } else { 1.0 };
        for k in 0..total {
            if k % ASK_EVERY_STEPS == 0 && !keep_going(time_share * k as f64 / total as f64) {
                return Err(TimeDomainError::Stopped);
            }
            self.positions(k, &mut st)?;
            self.predict(k, &mut st)?;
            let refreshed = self.step_flexibility(&mut st);
            self.newton(k, refreshed, &mut st)?;
            self.loads_and_wear(&mut st);
            if let Some(job) = post_job.as_mut() {
                job.publish(&st.record, false);
            }
            self.system
                .step(&st.rail_loads, &st.wheel_loads)
                .map_err(err_s)?;
            if !st.nh.is_empty() {
                self.online_contact(k, z, &mut st)?;
            }
            st.f_prev.copy_from_slice(&st.f);
            st.stats.steps += 1;
        }
        self.passage_wear(st, post_job, keep_going)
    }

    /// The loop state before the first step: the irregularity each site sees, the steady
    /// creepages as the lagged ones, zero forces and deposits.
    fn loop_state(&self, z: &[(Rail, &[f64])], total: usize) -> LoopState {
        let n = self.n_samples;
        let ns = self.sites.len();
        let mut seen: Vec<Vec<f64>> = Vec::with_capacity(ns);
        let mut slope: Vec<Vec<f64>> = Vec::with_capacity(ns);
        for site in &self.sites {
            let raw = z.iter().find(|(r, _)| *r == site.rail).map(|(_, x)| *x);
            match raw {
                Some(zr) => {
                    let (f, d) = self.filtered(zr, site.steady.a_m);
                    seen.push(f);
                    slope.push(d);
                }
                None => {
                    seen.push(vec![0.0; n]);
                    slope.push(vec![0.0; n]);
                }
            }
        }
        let lag = self
            .sites
            .iter()
            .map(|site| {
                [
                    site.steady.creepage_longitudinal,
                    site.steady.creepage_lateral,
                ]
            })
            .collect();
        let record: Vec<Vec<[f64; 3]>> = if self.post.is_some() && !self.online {
            vec![Vec::with_capacity(total); ns]
        } else {
            Vec::new()
        };
        let nh: Vec<NonHertz> = match (&self.post, self.online) {
            (Some(plans), true) => plans.iter().map(|pp| NonHertz::new(&pp.grid)).collect(),
            _ => Vec::new(),
        };
        let mut next_eval: Vec<f64> = vec![f64::NEG_INFINITY; ns];
        if let Some(plans) = &self.post {
            for (i, pp) in plans.iter().enumerate() {
                next_eval[i] = -(pp.pre_steps as f64) * pp.step_m;
            }
        }
        LoopState {
            seen,
            slope,
            deposit: vec![vec![0.0; n]; ns],
            f_prev: vec![0.0; 3 * ns],
            v_prev: vec![[0.0; 3]; ns],
            lag,
            pts: Vec::with_capacity(ns),
            rail_mot: Vec::with_capacity(ns),
            pred: vec![0.0; 3 * ns],
            d0: vec![0.0; 3 * ns],
            r_seen: vec![0.0; ns],
            s_c: vec![0.0; ns],
            in_window: vec![false; ns],
            smat: vec![0.0; 9 * ns * ns],
            s_rail: vec![0.0; 9 * ns * ns],
            s_rail_at: f64::NEG_INFINITY,
            f: vec![0.0; 3 * ns],
            outs: vec![LawOut::default(); ns],
            jac: vec![0.0; 9 * ns * ns],
            jac_keep: vec![0.0; 9 * ns * ns],
            jac_ok: false,
            jac_fresh_at_refresh: false,
            rhs: vec![0.0; 3 * ns],
            record,
            nh_wear: vec![vec![0.0; n]; if nh.is_empty() { 0 } else { ns }],
            nh,
            next_eval,
            last_eval: vec![f64::NAN; ns],
            rail_loads: Vec::with_capacity(ns),
            wheel_loads: Vec::with_capacity(ns),
            stats: PassageStats {
                dt_s: self.law.dt_s,
                min_normal_force_n: f64::INFINITY,
                max_normal_force_n: 0.0,
                min_nonhertz_force_n: f64::INFINITY,
                ..PassageStats::default()
            },
        }
    }

    /// Positions of the contacts at the end of step `k`: the rail point under each, the
    /// irregularity it sees (faded in over the run-in, moved by the contact-point shift)
    /// and where along the measured pass it deposits.
    fn positions(&self, k: usize, st: &mut LoopState) -> Result<(), TimeDomainError> {
        let n = self.n_samples;
        let m = self.steps_per_sample;
        let h = self.law.speed_m_s * self.law.dt_s;
        let n_meas = n * m;
        let x_start = self.x_ref_m - self.run_in_steps as f64 * h;
        let run_in_len = self.run_in_steps as f64 * h;
        st.pts.clear();
        for (i, site) in self.sites.iter().enumerate() {
            // Steps since this site passed x_ref (negative during the run-in).
            let j = (k + 1) as i64 - self.run_in_steps as i64 - site.offset_steps as i64;
            st.in_window[i] = j >= 0 && (j as usize) < n_meas;
            let jj = j.rem_euclid(n_meas as i64) as usize;
            let (i0, frac) = (jj / m, (jj % m) as f64 / m as f64);
            let i1 = (i0 + 1) % n;
            let dist = j as f64 * h + run_in_len;
            let ramp = ramp(dist / (0.5 * run_in_len));
            let (seen, slope) = (&st.seen[i], &st.slope[i]);
            let r = ramp * (seen[i0] * (1.0 - frac) + seen[i1] * frac);
            let shift = if self.point_shift {
                self.wheel_radius_m * ramp * (slope[i0] * (1.0 - frac) + slope[i1] * frac)
            } else {
                0.0
            };
            let s_pos = jj as f64 * h + shift;
            st.s_c[i] = s_pos;
            st.r_seen[i] = if shift != 0.0 {
                ramp * interp_periodic(seen, s_pos / self.dx_m)
            } else {
                r
            };
            let x_track = x_start + (k + 1) as f64 * h - site.offset_steps as f64 * h + shift;
            st.pts.push(
                self.system
                    .track()
                    .rail_point(site.rail_index, x_track)
                    .map_err(err_s)?,
            );
        }
        Ok(())
    }

    /// Motions at t_n at the new points, and the prediction of the end-of-step relative
    /// displacements with the last forces held (the rail motions of consecutive sites in
    /// pairs: the two wheels of a wheelset).
    fn predict(&self, k: usize, st: &mut LoopState) -> Result<(), TimeDomainError> {
        let dt = self.law.dt_s;
        st.rail_mot.clear();
        for pair in st.pts.chunks(2) {
            match pair {
                [a, b] => st.rail_mot.extend(self.system.rail_motion_pair_at(a, b)),
                [a] => st.rail_mot.push(self.system.rail_motion_at(a)),
                _ => {}
            }
        }
        for (i, site) in self.sites.iter().enumerate() {
            let w = self
                .system
                .wheel_motion(site.ws, site.rail_index)
                .map_err(err_s)?;
            let r = st.rail_mot[i];
            let u = [
                w.longitudinal_m,
                w.lateral_m - r.lateral_m,
                w.vertical_m - r.vertical_m,
            ];
            let vel = [
                w.longitudinal_m_s,
                w.lateral_m_s - r.lateral_m_s,
                w.vertical_m_s - r.vertical_m_s,
            ];
            for d in 0..3 {
                let a = if k > 0 {
                    (vel[d] - st.v_prev[i][d]) / dt
                } else {
                    0.0
                };
                st.pred[3 * i + d] = u[d] + vel[d] * dt + 0.5 * a * dt * dt;
                st.d0[3 * i + d] = u[d];
            }
            st.v_prev[i] = vel;
        }
        Ok(())
    }

    /// Step flexibility: wheels (constant) + rails at the new points. The rail part changes
    /// with the position in the sleeper bay; it is refreshed whenever the wheels have moved
    /// 1/64 of a bay (≈ 1 cm: < 1 % change of the flexibility; it only weights the implicit
    /// update, the structure itself is stepped exactly). Returns whether it was refreshed.
    fn step_flexibility(&self, st: &mut LoopState) -> bool {
        let ns = self.sites.len();
        let s_rail_tol = self.sleeper_spacing_m / 64.0;
        let moved = (st.pts[0].x_m - st.s_rail_at).abs();
        let refreshed = moved >= s_rail_tol;
        if refreshed {
            st.s_rail_at = st.pts[0].x_m;
            st.s_rail.iter_mut().for_each(|x| *x = 0.0);
        }
        st.smat.copy_from_slice(&self.s_wheel);
        if moved < s_rail_tol {
            for (m, r) in st.smat.iter_mut().zip(&st.s_rail) {
                *m += r;
            }
            return refreshed;
        }
        for i in 0..ns {
            for j in 0..ns {
                if self.sites[i].ws != self.sites[j].ws {
                    continue;
                }
                let (pi, pj) = (&st.pts[i], &st.pts[j]);
                let sy = self
                    .system
                    .rail_step_flexibility(TrackDirection::Lateral, pi, pj);
                let sz = self
                    .system
                    .rail_step_flexibility(TrackDirection::Vertical, pi, pj);
                st.s_rail[idx(ns, i, 1, j, 1)] = sy;
                st.s_rail[idx(ns, i, 2, j, 2)] = sz;
                st.smat[idx(ns, i, 1, j, 1)] += sy;
                st.smat[idx(ns, i, 2, j, 2)] += sz;
            }
        }
        refreshed
    }

    /// Newton on f = Law(P + S (f − f_prev)) for the forces of step `k`; chord steps with
    /// the last Jacobian where it still contracts (`reuse_jacobian`, see
    /// [`JACOBIAN_CONTRACTION`]). At most [`MAX_NEWTON`] iterations; a residual above
    /// 1e-6 of the steady load at the end is an error.
    fn newton(&self, k: usize, refreshed: bool, st: &mut LoopState) -> Result<(), TimeDomainError> {
        let ns = self.sites.len();
        let n0_ref = self
            .sites
            .iter()
            .map(|s| s.steady.normal_force_n)
            .fold(0.0, f64::max);
        if refreshed {
            st.jac_fresh_at_refresh = false;
        }
        st.f.copy_from_slice(&st.f_prev);
        let mut iters = 0;
        let mut res_norm;
        let mut res_last = f64::INFINITY;
        let mut chord = false;
        loop {
            // Residual and law Jacobian at the current f.
            let mut max_res: f64 = 0.0;
            for i in 0..ns {
                let d = self.displacement(i, &st.pred, &st.smat, &st.f, &st.f_prev);
                let out = self
                    .law_at(i, d, &st.d0, st.r_seen[i], st.lag[i])
                    .map_err(|what| TimeDomainError::Contact { step: k, what })?;
                st.outs[i] = out;
                for a in 0..3 {
                    st.rhs[3 * i + a] = out.f[a] - st.f[3 * i + a];
                    max_res = max_res.max(st.rhs[3 * i + a].abs());
                }
            }
            res_norm = max_res;
            if max_res <= NEWTON_TOL * n0_ref || iters >= MAX_NEWTON {
                break;
            }
            // A chord step that did not contract enough: back to Newton.
            if chord && max_res > JACOBIAN_CONTRACTION * res_last {
                st.jac_ok = false;
            }
            res_last = max_res;
            chord = self.reuse_jacobian && st.jac_ok && st.jac_fresh_at_refresh;
            if chord {
                st.jac.copy_from_slice(&st.jac_keep);
                st.stats.chord_iterations += 1;
            } else {
                self.jacobian(k, st)?;
            }
            // Solve J Δf = rhs (rhs = Law − f); f += Δf.
            solve_dense(&mut st.jac, &mut st.rhs, 3 * ns).map_err(|_| {
                TimeDomainError::NotConverged {
                    step: k,
                    residual_n: res_norm,
                    iterations: iters,
                }
            })?;
            for a in 0..3 * ns {
                st.f[a] += st.rhs[a];
            }
            iters += 1;
        }
        if res_norm.is_nan() || res_norm > 1e-6 * n0_ref {
            return Err(TimeDomainError::NotConverged {
                step: k,
                residual_n: res_norm,
                iterations: iters,
            });
        }
        st.stats.newton_iterations += iters;
        st.stats.max_newton_iterations = st.stats.max_newton_iterations.max(iters);
        st.stats.max_residual_n = st.stats.max_residual_n.max(res_norm);
        Ok(())
    }

    /// The Newton matrix J = I − L' S at the current forces (L' block-diagonal, the law's
    /// central finite differences per contact), kept for the chord steps.
    fn jacobian(&self, k: usize, st: &mut LoopState) -> Result<(), TimeDomainError> {
        let ns = self.sites.len();
        let h = self.law.speed_m_s * self.law.dt_s;
        for x in st.jac.iter_mut() {
            *x = 0.0;
        }
        for i in 0..ns {
            let d = self.displacement(i, &st.pred, &st.smat, &st.f, &st.f_prev);
            let steps = [1e-6 * h, 1e-6 * h, 1e-6 * self.sites[i].steady.approach_m];
            let mut lp = [[0.0; 3]; 3]; // lp[a][c] = ∂f_a/∂d_c
            for c in 0..3 {
                let mut dp = d;
                dp[c] += steps[c];
                let mut dm = d;
                dm[c] -= steps[c];
                let op = self
                    .law_at(i, dp, &st.d0, st.r_seen[i], st.lag[i])
                    .map_err(|what| TimeDomainError::Contact { step: k, what })?;
                let om = self
                    .law_at(i, dm, &st.d0, st.r_seen[i], st.lag[i])
                    .map_err(|what| TimeDomainError::Contact { step: k, what })?;
                for a in 0..3 {
                    lp[a][c] = (op.f[a] - om.f[a]) / (2.0 * steps[c]);
                }
            }
            for a in 0..3 {
                for j in 0..ns {
                    for b in 0..3 {
                        let mut sum = 0.0;
                        for c in 0..3 {
                            sum += lp[a][c] * st.smat[idx(ns, i, c, j, b)];
                        }
                        st.jac[idx(ns, i, a, j, b)] = -sum;
                    }
                }
                st.jac[idx(ns, i, a, i, a)] += 1.0;
            }
        }
        st.jac_keep.copy_from_slice(&st.jac);
        st.jac_ok = true;
        st.jac_fresh_at_refresh = true;
        Ok(())
    }

    /// The motion (approach change d_z, ξ, η) of site `i` at the end of the converged step.
    fn motion(&self, i: usize, st: &LoopState) -> [f64; 3] {
        let site = &self.sites[i];
        let vdt = self.law.speed_m_s * self.law.dt_s;
        let d = self.displacement(i, &st.pred, &st.smat, &st.f, &st.f_prev);
        [
            d[2],
            site.steady.creepage_longitudinal + (d[0] - st.d0[3 * i]) / vdt,
            site.steady.creepage_lateral + (d[1] - st.d0[3 * i + 1]) / vdt,
        ]
    }

    /// The converged forces as loads on the wheels and (opposite) on the rails; the
    /// record of the motion for the post-processing; the wear of the online law deposited
    /// at each contact in the measured pass, and the force extremes there.
    fn loads_and_wear(&self, st: &mut LoopState) {
        let n = self.n_samples;
        let h = self.law.speed_m_s * self.law.dt_s;
        st.rail_loads.clear();
        st.wheel_loads.clear();
        let mut lost = false;
        for (i, site) in self.sites.iter().enumerate() {
            let fi = [st.f[3 * i], st.f[3 * i + 1], st.f[3 * i + 2]];
            st.wheel_loads.push(WheelLoad {
                wheelset: site.ws,
                wheel: site.rail_index,
                longitudinal_n: if self.longitudinal_dynamics() {
                    fi[0]
                } else {
                    0.0
                },
                lateral_n: fi[1],
                vertical_n: fi[2],
            });
            st.rail_loads.push(RailLoad {
                rail: site.rail_index,
                x_m: st.pts[i].x_m,
                vertical_n: -fi[2],
                lateral_n: -fi[1],
            });
            let out = st.outs[i];
            st.lag[i] = out.lagged;
            if !st.record.is_empty() {
                let m3 = self.motion(i, st);
                st.record[i].push(m3);
            }
            if out.n <= 0.0 {
                lost = true;
            }
            if st.in_window[i] {
                let stats = &mut st.stats;
                stats.min_normal_force_n = stats.min_normal_force_n.min(out.n);
                stats.max_normal_force_n = stats.max_normal_force_n.max(out.n);
                let w = wear_depth(&self.law, out.t, out.gamma, out.mu, out.b, &site.steady);
                // Depth per passage at the contact position: w per rolled length, this
                // step rolls h, deposited over a sample dx (hat weights).
                let amount = site.weight * w * h / self.dx_m;
                let u = st.s_c[i] / self.dx_m;
                let i0 = u.floor();
                let fr = u - i0;
                let i0 = (i0 as i64).rem_euclid(n as i64) as usize;
                st.deposit[i][i0] += amount * (1.0 - fr);
                st.deposit[i][(i0 + 1) % n] += amount * fr;
            }
        }
        if lost {
            st.stats.contact_loss_steps += 1;
        }
    }

    /// Online non-Hertzian contact (`time_domain_online`): when a site has rolled one grid
    /// element, evaluate it for this step's converged motion and hold its difference to the
    /// online law until the next evaluation (a lag of at most one element).
    fn online_contact(
        &mut self,
        k: usize,
        z: &[(Rail, &[f64])],
        st: &mut LoopState,
    ) -> Result<(), TimeDomainError> {
        let h = self.law.speed_m_s * self.law.dt_s;
        let v = self.law.speed_m_s;
        for i in 0..self.sites.len() {
            let site = &self.sites[i];
            let j = (k + 1) as i64 - self.run_in_steps as i64 - site.offset_steps as i64;
            let x = j as f64 * h;
            if x < st.next_eval[i] {
                continue;
            }
            let m3 = self.motion(i, st);
            let site = &self.sites[i];
            let zr = z.iter().find(|(r, _)| *r == site.rail).map(|(_, x)| *x);
            let friction = contact_friction(&self.friction_law[i], self.friction_modifier[i]);
            let b0 = site.steady.b_m;
            let rail_on = self.rails.contains(&site.rail);
            let law_out = st.outs[i];
            let wear_law = self.wear_law();
            let dx = self.dx_m;
            let Some(plans) = self.post.as_mut() else {
                break;
            };
            let pp = &mut plans[i];
            let shift = if st.last_eval[i].is_finite() {
                x - st.last_eval[i]
            } else {
                pp.step_m
            };
            let measured = st.in_window[i] && rail_on;
            let forces = st.nh[i]
                .eval(
                    pp,
                    x,
                    m3,
                    shift,
                    zr,
                    dx,
                    &friction,
                    v,
                    &wear_law,
                    measured,
                    &mut st.stats,
                )
                .map_err(|what| TimeDomainError::Contact {
                    step: k,
                    what: format!("online non-Hertzian contact: {what}"),
                })?;
            if measured {
                st.nh[i].deposit(
                    &pp.grid,
                    &mut st.nh_wear[i],
                    dx,
                    x,
                    shift,
                    b0,
                    forces.is_some(),
                );
            }
            let [nf, fx, fy] = forces.unwrap_or([0.0; 3]);
            self.correction[i] = [
                fx - law_out.creep[0],
                fy - law_out.creep[1],
                -(nf - law_out.n),
            ];
            st.last_eval[i] = x;
            st.next_eval[i] += pp.step_m;
            if x >= st.next_eval[i] {
                st.next_eval[i] = x + pp.step_m;
            }
            st.stats.contact_step_m = pp.step_m;
        }
        Ok(())
    }

    /// The wear of the passage after the time loop: the online law's per evaluated rail
    /// (each site's deposit filtered over its patch), and the non-Hertzian contact's
    /// (online, or post-processed by the workers, which this joins).
    fn passage_wear(
        &mut self,
        st: LoopState,
        post_job: Option<PostJob>,
        keep_going: &mut dyn FnMut(f64) -> bool,
    ) -> Result<PassageWear, TimeDomainError> {
        let mut stats = st.stats;
        let online: Vec<Vec<f64>> = self
            .sites
            .iter()
            .enumerate()
            .map(|(i, site)| {
                if !self.rails.contains(&site.rail) {
                    Vec::new()
                } else if self.filter {
                    self.filtered(&st.deposit[i], site.steady.a_m).0
                } else {
                    st.deposit[i].clone()
                }
            })
            .collect();
        let out = self.wear_per_rail(&online, false);
        for (rail, w) in &out {
            if w.iter().any(|x| !x.is_finite()) {
                return Err(TimeDomainError::Contact {
                    step: stats.steps,
                    what: format!("wear of the {rail:?} rail is not finite"),
                });
            }
        }
        if stats.min_normal_force_n == f64::INFINITY {
            stats.min_normal_force_n = 0.0;
        }
        let rails = if !st.nh.is_empty() {
            self.wear_per_rail(&st.nh_wear, true)
        } else if self.post.is_some() {
            stats.min_nonhertz_force_n = f64::INFINITY;
            let per_site = match post_job {
                Some(job) => self.finish_post(job, &st.record, &mut stats, keep_going)?,
                None => vec![Vec::new(); self.sites.len()],
            };
            let out_pp = self.wear_per_rail(&per_site, true);
            if stats.min_nonhertz_force_n == f64::INFINITY {
                stats.min_nonhertz_force_n = 0.0;
            }
            out_pp
        } else {
            out.clone()
        };
        if stats.min_nonhertz_force_n == f64::INFINITY {
            stats.min_nonhertz_force_n = 0.0;
        }
        Ok(PassageWear {
            rails,
            online_rails: out,
            stats,
        })
    }

    /// Wear per evaluated rail, in the order of [`Self::rails`]: the sum of `per_site` over
    /// the sites on that rail, each scaled by the site's weight if `weighted` (an empty
    /// entry adds nothing).
    fn wear_per_rail(&self, per_site: &[Vec<f64>], weighted: bool) -> Vec<(Rail, Vec<f64>)> {
        let mut out = Vec::with_capacity(self.rails.len());
        for &rail in &self.rails {
            let mut w = vec![0.0; self.n_samples];
            for (i, site) in self.sites.iter().enumerate() {
                if site.rail != rail {
                    continue;
                }
                for (a, b) in w.iter_mut().zip(&per_site[i]) {
                    *a += if weighted { site.weight * b } else { *b };
                }
            }
            out.push((rail, w));
        }
        out
    }

    fn displacement(
        &self,
        i: usize,
        pred: &[f64],
        smat: &[f64],
        f: &[f64],
        f_prev: &[f64],
    ) -> [f64; 3] {
        let ns = self.sites.len();
        let mut d = [pred[3 * i], pred[3 * i + 1], pred[3 * i + 2]];
        for (a, da) in d.iter_mut().enumerate() {
            for j in 0..ns {
                for b in 0..3 {
                    let s = smat[idx(ns, i, a, j, b)];
                    if s != 0.0 {
                        *da += s * (f[3 * j + b] - f_prev[3 * j + b]);
                    }
                }
            }
        }
        d
    }

    /// The contact law of site `i` at end-of-step relative displacement `d`.
    fn law_at(
        &self,
        i: usize,
        d: [f64; 3],
        d0: &[f64],
        r: f64,
        lag_prev: [f64; 2],
    ) -> Result<LawOut, String> {
        let site = &self.sites[i];
        let st = &site.steady;
        let vdt = self.law.speed_m_s * self.law.dt_s;
        let delta = st.approach_m + d[2] + r;
        let n = if delta > 0.0 {
            site.c_h * delta.powf(1.5)
        } else {
            0.0
        };
        let xi = if self.longitudinal_dynamics() {
            st.creepage_longitudinal + (d[0] - d0[3 * i]) / vdt
        } else {
            st.creepage_longitudinal
        };
        let eta = st.creepage_lateral + (d[1] - d0[3 * i + 1]) / vdt;
        let lagged = match self.lag_alpha[i] {
            Some(al) => [
                al * lag_prev[0] + (1.0 - al) * xi,
                al * lag_prev[1] + (1.0 - al) * eta,
            ],
            None => [xi, eta],
        };
        let mut out = LawOut {
            n,
            lagged,
            gamma: xi.hypot(eta),
            b: st.b_m * (n / st.normal_force_n).max(0.0).cbrt(),
            ..LawOut::default()
        };
        let (mut fx, mut fy, mu) = if n > 0.0 {
            creep_force(&self.law, st, n, lagged)?
        } else {
            (0.0, 0.0, st.friction)
        };
        if self.full_sliding_coulomb() && st.full_sliding && n > 0.0 {
            // Coulomb along the slip, with the law's sign convention (the force opposes the
            // creepage).
            let g = lagged[0].hypot(lagged[1]);
            if g > 0.0 {
                let sgn = if fx * lagged[0] + fy * lagged[1] <= 0.0 {
                    -1.0
                } else {
                    1.0
                };
                fx = sgn * mu * n * lagged[0] / g;
                fy = sgn * mu * n * lagged[1] / g;
            }
        }
        out.mu = mu;
        out.t = fx.hypot(fy);
        out.creep = [fx, fy];
        let flange = if site.flange {
            -FLANGE_STIFFNESS_N_M * d[1]
        } else {
            0.0
        };
        let c = self.correction[i];
        out.f = [
            fx - site.f0[0] + c[0],
            fy - site.f0[1] + flange + c[1],
            -(n - st.normal_force_n) + c[2],
        ];
        Ok(out)
    }
}

/// Fade-in of the irregularity over the first half of the run-in: 0 → 1 (raised cosine).
fn ramp(u: f64) -> f64 {
    if u <= 0.0 {
        0.0
    } else if u >= 1.0 {
        1.0
    } else {
        0.5 * (1.0 - (std::f64::consts::PI * u).cos())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fade-in is 0 before, 1 after, monotone.
    #[test]
    fn ramp_shape() {
        assert_eq!(ramp(-1.0), 0.0);
        assert_eq!(ramp(2.0), 1.0);
        assert!(ramp(0.25) < ramp(0.5) && ramp(0.5) < ramp(0.75));
        assert!((ramp(0.5) - 0.5).abs() < 1e-15);
    }
}
