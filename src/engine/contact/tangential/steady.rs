//! Steady rolling solved as such: the steady equations on the grid by an active-set
//! (semi-smooth) Newton method whose linear steps are right-preconditioned GMRES.
//!
//! The steady discretisation is the rolling step's with Δq = dx at its fixed point p″ = p
//! (CONTACT's steady discretisation): the material at element (i, j) was at (i + 1, j) one
//! step before, so the slip times Δq is
//! `F(p) = C (p − S p) + Δq·w`, `(S p)_(i,j) = p_(i+1,j)` (zero beyond the leading edge),
//! `w = (ξ − φ y, η + φ (x + δ))`, with `δ` the spin offset ([`SpinOffset`]). Coulomb's law:
//! `|p_i| ≤ g_i = µ p_n,i`; `F_i = 0` where `|p_i| < g_i` (stick); `p_i = −g_i F_i/|F_i|`
//! where sliding. The operator `C (I − S)` is not symmetric, so unlike the transient step this
//! is not a convex programme; it is solved directly:
//! 1. sets from the current p: an element on its bound whose slip opposes its traction
//!    (`λ = −F·p̂ > 0`) slips, every other loaded element sticks;
//! 2. Newton step on that face: stick elements move freely, slip elements along their
//!    tangent `t = p̂⊥` with the disc curvature `λ/g` (the same face system as the transient
//!    active-set CG, with `C (I − S)` for `C`), solved by GMRES preconditioned by the
//!    element's own coefficient of `C (I − S)`, `C(0) − C(dx, 0)`;
//! 3. slip elements back on their circle, stick elements outside their disc onto it.
//!
//! Stopping rule relative to the solution, not to µN: the KKT residual
//! `Σ_i |Π_i(p_i − F_i/d) − p_i| / max(Σ_i |p_i|, Σ_i |Π_i(p_i − F_i/d)|)`, d the mean
//! diagonal of `C (I − S)`, so that creepages of 1e-7 (forces of 1e-5 µN) come out to the
//! same relative accuracy as large ones; zero creepage gives p = 0 at once.

use super::{
    ContactError, Creepage, ElementState, Friction, TangentialSolution, TangentialSolver, norm2,
    project,
};
use crate::engine::contact::influence::tangential_coefficients;

/// Where the spin part of the rigid slip is evaluated along x in steady rolling.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SpinOffset {
    /// At the element centre: `w_y = η + φ x_i`.
    #[default]
    ElementCentre,
    /// CONTACT's default for rolling problems: `w_y = η + φ (x_i + Δq/6)` (steady-oracle.json
    /// `conventions.creepages`). Both conventions tend to the same limit as the grid is
    /// refined: the offset equals a lateral creepage φ·dx/6 (tests/contact_steady_oracle.rs).
    Contact,
}

impl SpinOffset {
    /// The offset δ along x [m] for a rolling step `dq_m`.
    pub fn offset_m(self, dq_m: f64) -> f64 {
        match self {
            SpinOffset::ElementCentre => 0.0,
            SpinOffset::Contact => dq_m / 6.0,
        }
    }
}

/// How [`TangentialSolver::steady`] reaches the steady state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SteadyMethod {
    /// The steady equations solved as such (this module); Coulomb friction. A slip-velocity
    /// dependent law falls back to [`SteadyMethod::RollFromRest`].
    #[default]
    Direct,
    /// Transient rolling steps from rest until the traction stops changing.
    RollFromRest,
}

/// Newton rounds before the direct solver gives up (the oracle cases need 4–12).
const MAX_ROUNDS: usize = 80;
/// GMRES restart length.
const RESTART: usize = 40;

const EXTERIOR: u8 = 0;
const STICK: u8 = 1;
const SLIP: u8 = 2;

/// Scratch of the direct steady solver, allocated on its first use per solver.
#[derive(Debug, Clone)]
pub(super) struct SteadyWork {
    /// Diagonal of `C (I − S)`, `[xx, yy]` [m/Pa].
    diag: [f64; 2],
    /// Rigid slip times Δq.
    rigid: Vec<[f64; 2]>,
    /// `F(p)`.
    f: Vec<[f64; 2]>,
    /// `p − S p` (operand of C).
    diff: Vec<[f64; 2]>,
    kind: Vec<u8>,
    tangent: Vec<[f64; 2]>,
    curv: Vec<f64>,
    /// Inverse preconditioner per element and component.
    minv: Vec<[f64; 2]>,
    rhs: Vec<[f64; 2]>,
    step: Vec<[f64; 2]>,
    tmp: Vec<[f64; 2]>,
    basis: Vec<Vec<[f64; 2]>>,
    hess: Vec<f64>,
    cs: Vec<f64>,
    sn: Vec<f64>,
    gv: Vec<f64>,
}

impl SteadyWork {
    fn new(solver: &TangentialSolver) -> SteadyWork {
        let g = solver.grid;
        let n = g.len();
        let m = solver.material;
        let c0 = tangential_coefficients(0.0, 0.0, g.dx_m, g.dy_m, &m);
        let c1 = tangential_coefficients(g.dx_m, 0.0, g.dx_m, g.dy_m, &m);
        let z = vec![[0.0; 2]; n];
        SteadyWork {
            diag: [c0[0] - c1[0], c0[2] - c1[2]],
            rigid: z.clone(),
            f: z.clone(),
            diff: z.clone(),
            kind: vec![EXTERIOR; n],
            tangent: z.clone(),
            curv: vec![0.0; n],
            minv: z.clone(),
            rhs: z.clone(),
            step: z.clone(),
            tmp: z.clone(),
            basis: vec![z; RESTART + 1],
            hess: vec![0.0; (RESTART + 1) * RESTART],
            cs: vec![0.0; RESTART],
            sn: vec![0.0; RESTART],
            gv: vec![0.0; RESTART + 1],
        }
    }
}

fn dot(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| x[0] * y[0] + x[1] * y[1])
        .sum()
}

impl TangentialSolver {
    /// Steady rolling solved directly from the initial traction `initial` (zero when `None`;
    /// a neighbouring solution of a sweep makes a good start). Coulomb friction; other laws
    /// are solved by rolling from rest. Returns the solution with `iterations` the FFT
    /// products and `friction_iterations` the Newton rounds.
    pub fn steady_from(
        &mut self,
        pressure_pa: &[f64],
        creepage: &Creepage,
        friction: &Friction,
        speed_m_s: f64,
        initial: Option<&[[f64; 2]]>,
    ) -> Result<TangentialSolution, ContactError> {
        let state = super::RollingState::at_rest(&self.grid);
        self.validate(pressure_pa, creepage, friction, speed_m_s, &state)?;
        if let Some(p) = initial
            && p.len() != self.grid.len()
        {
            return Err(ContactError::LengthMismatch {
                field: "initial traction",
                len: p.len(),
                expected: self.grid.len(),
            });
        }
        let Friction::Constant(mu) = *friction else {
            return self.steady_rolled(pressure_pa, creepage, friction, speed_m_s);
        };
        let mut work = match self.steady_work.take() {
            Some(w) => w,
            None => Box::new(SteadyWork::new(self)),
        };
        let r = self.steady_direct(pressure_pa, creepage, mu, speed_m_s, initial, &mut work);
        self.steady_work = Some(work);
        r
    }

    fn steady_direct(
        &mut self,
        pressure_pa: &[f64],
        creepage: &Creepage,
        mu: f64,
        speed_m_s: f64,
        initial: Option<&[[f64; 2]]>,
        work: &mut SteadyWork,
    ) -> Result<TangentialSolution, ContactError> {
        let n = self.grid.len();
        let dq = self.grid.dx_m;
        let delta = self.options.spin_offset.offset_m(dq);
        for k in 0..n {
            self.bound[k] = mu * pressure_pa[k];
        }
        for j in 0..self.grid.ny {
            let y = self.grid.y(j);
            for i in 0..self.grid.nx {
                let x = self.grid.x(i) + delta;
                work.rigid[j * self.grid.nx + i] = [
                    (creepage.longitudinal - creepage.spin_per_m * y) * dq,
                    (creepage.lateral + creepage.spin_per_m * x) * dq,
                ];
            }
        }
        let mut p = match initial {
            Some(p0) => p0.to_vec(),
            None => vec![[0.0; 2]; n],
        };
        for k in 0..n {
            p[k] = project(p[k], self.bound[k]);
        }
        let tol = self.options.tolerance;
        let mut products = 0usize;
        let mut residual = f64::INFINITY;
        let mut rounds = 0usize;
        let mut converged = false;
        while rounds < MAX_ROUNDS && products < self.options.max_iterations {
            self.steady_residual_f(&p, work);
            products += 1;
            residual = self.classify(&p, work);
            if residual < tol {
                converged = true;
                break;
            }
            rounds += 1;
            let forcing = residual.min(0.1).max(0.5 * tol / residual).min(0.1);
            products += self.newton_step(work, forcing);
            for k in 0..n {
                match work.kind[k] {
                    SLIP => {
                        let s = work.step[k];
                        let q = [p[k][0] + s[0], p[k][1] + s[1]];
                        let a = norm2(q[0], q[1]);
                        let g = self.bound[k];
                        p[k] = if a > 0.0 {
                            [q[0] * g / a, q[1] * g / a]
                        } else {
                            q
                        };
                    }
                    STICK => {
                        let s = work.step[k];
                        p[k] = project([p[k][0] + s[0], p[k][1] + s[1]], self.bound[k]);
                    }
                    _ => p[k] = [0.0; 2],
                }
            }
        }
        if !converged {
            return Err(ContactError::NotConverged {
                solver: "steady tangential (direct Newton)",
                iterations: products,
                residual,
            });
        }
        let mut out = TangentialSolution {
            traction_pa: p,
            slip_velocity_m_s: vec![[0.0; 2]; n],
            state: vec![ElementState::Exterior; n],
            mu: vec![mu; n],
            ..TangentialSolution::default()
        };
        for k in 0..n {
            out.state[k] = match work.kind[k] {
                SLIP => {
                    let f = work.f[k];
                    let t = out.traction_pa[k];
                    let a = norm2(t[0], t[1]);
                    let mag = norm2(f[0], f[1]) / dq * speed_m_s;
                    out.slip_velocity_m_s[k] = [-t[0] / a * mag, -t[1] / a * mag];
                    ElementState::Slip
                }
                STICK => ElementState::Stick,
                _ => ElementState::Exterior,
            };
        }
        self.summarise(&mut out);
        out.iterations = products;
        out.residual = residual;
        out.friction_iterations = rounds;
        Ok(out)
    }

    /// `work.f = C (p − S p) + Δq·w` (one FFT product).
    fn steady_residual_f(&mut self, p: &[[f64; 2]], work: &mut SteadyWork) {
        self.apply_steady(p, &mut work.diff, &mut work.f);
        for (f, w) in work.f.iter_mut().zip(&work.rigid) {
            f[0] += w[0];
            f[1] += w[1];
        }
    }

    /// `out = C (v − S v)` with `diff` as scratch.
    fn apply_steady(&mut self, v: &[[f64; 2]], diff: &mut [[f64; 2]], out: &mut [[f64; 2]]) {
        let nx = self.grid.nx;
        for (row_v, row_d) in v.chunks_exact(nx).zip(diff.chunks_exact_mut(nx)) {
            for i in 0..nx {
                let next = if i + 1 < nx { row_v[i + 1] } else { [0.0; 2] };
                row_d[i] = [row_v[i][0] - next[0], row_v[i][1] - next[1]];
            }
        }
        self.influence.apply(diff, out);
    }

    /// Sets, tangents, disc curvatures and preconditioner from `p` and `work.f`; returns the
    /// KKT residual relative to the solution (module doc).
    fn classify(&self, p: &[[f64; 2]], work: &mut SteadyWork) -> f64 {
        let d = 0.5 * (work.diag[0] + work.diag[1]);
        let (mut res, mut sum_p, mut sum_q) = (0.0, 0.0, 0.0);
        for k in 0..p.len() {
            let g = self.bound[k];
            if g <= 0.0 {
                work.kind[k] = EXTERIOR;
                work.minv[k] = [0.0; 2];
                continue;
            }
            let (f, pk) = (work.f[k], p[k]);
            let q = project([pk[0] - f[0] / d, pk[1] - f[1] / d], g);
            res += norm2(q[0] - pk[0], q[1] - pk[1]);
            let a = norm2(pk[0], pk[1]);
            sum_p += a;
            sum_q += norm2(q[0], q[1]);
            let lambda = if a > 0.0 {
                -(f[0] * pk[0] + f[1] * pk[1]) / a
            } else {
                0.0
            };
            if a >= g * (1.0 - 1e-9) && lambda > 0.0 {
                let t = [-pk[1] / a, pk[0] / a];
                work.kind[k] = SLIP;
                work.tangent[k] = t;
                work.curv[k] = lambda / g;
                let m =
                    1.0 / (work.diag[0] * t[0] * t[0] + work.diag[1] * t[1] * t[1] + lambda / g);
                work.minv[k] = [m, m];
            } else {
                work.kind[k] = STICK;
                work.minv[k] = [1.0 / work.diag[0], 1.0 / work.diag[1]];
            }
        }
        let scale = sum_p.max(sum_q);
        if scale > 0.0 { res / scale } else { 0.0 }
    }

    /// Face operator `out = P C (I − S) v + (λ/g) v` on the slip elements (module doc).
    fn apply_face(&mut self, v: &[[f64; 2]], work: &mut SteadyWork, out: &mut [[f64; 2]]) {
        self.apply_steady(v, &mut work.diff, out);
        for k in 0..v.len() {
            out[k] = match work.kind[k] {
                STICK => out[k],
                SLIP => {
                    let t = work.tangent[k];
                    let c = out[k][0] * t[0] + out[k][1] * t[1];
                    let cv = work.curv[k];
                    [c * t[0] + cv * v[k][0], c * t[1] + cv * v[k][1]]
                }
                _ => [0.0; 2],
            };
        }
    }

    /// Newton step `work.step` on the face: `A step = −P F` by right-preconditioned restarted
    /// GMRES to `forcing` times the initial residual. Returns the FFT products used.
    fn newton_step(&mut self, work: &mut SteadyWork, forcing: f64) -> usize {
        let n = self.grid.len();
        for k in 0..n {
            let f = work.f[k];
            work.rhs[k] = match work.kind[k] {
                STICK => [-f[0], -f[1]],
                SLIP => {
                    let t = work.tangent[k];
                    let c = -(f[0] * t[0] + f[1] * t[1]);
                    [c * t[0], c * t[1]]
                }
                _ => [0.0; 2],
            };
        }
        work.step.iter_mut().for_each(|s| *s = [0.0; 2]);
        let r0 = dot(&work.rhs, &work.rhs).sqrt();
        if r0 == 0.0 {
            return 0;
        }
        let target = forcing * r0;
        let mut products = 0usize;
        let mut basis = std::mem::take(&mut work.basis);
        let mut tmp = std::mem::take(&mut work.tmp);
        // Residual of the current step: rhs − A step (step = 0 at the first cycle).
        basis[0].copy_from_slice(&work.rhs);
        let mut beta = r0;
        for _cycle in 0..10 {
            if beta <= target {
                break;
            }
            basis[0].iter_mut().for_each(|v| {
                v[0] /= beta;
                v[1] /= beta;
            });
            work.gv.iter_mut().for_each(|g| *g = 0.0);
            work.gv[0] = beta;
            let mut used = 0;
            for j in 0..RESTART {
                // w = A M v_j
                for k in 0..n {
                    let m = work.minv[k];
                    tmp[k] = [m[0] * basis[j][k][0], m[1] * basis[j][k][1]];
                }
                let (head, tail) = basis.split_at_mut(j + 1);
                let w = &mut tail[0];
                self.apply_face(&tmp, work, w);
                products += 1;
                for (i, v) in head.iter().enumerate() {
                    let h = dot(w, v);
                    work.hess[i * RESTART + j] = h;
                    for (a, b) in w.iter_mut().zip(v) {
                        a[0] -= h * b[0];
                        a[1] -= h * b[1];
                    }
                }
                let hn = dot(w, w).sqrt();
                work.hess[(j + 1) * RESTART + j] = hn;
                if hn > 0.0 {
                    w.iter_mut().for_each(|a| {
                        a[0] /= hn;
                        a[1] /= hn;
                    });
                }
                for i in 0..j {
                    let (a, b) = (work.hess[i * RESTART + j], work.hess[(i + 1) * RESTART + j]);
                    work.hess[i * RESTART + j] = work.cs[i] * a + work.sn[i] * b;
                    work.hess[(i + 1) * RESTART + j] = -work.sn[i] * a + work.cs[i] * b;
                }
                let (a, b) = (work.hess[j * RESTART + j], work.hess[(j + 1) * RESTART + j]);
                let r = a.hypot(b);
                let (c, s) = if r > 0.0 { (a / r, b / r) } else { (1.0, 0.0) };
                work.cs[j] = c;
                work.sn[j] = s;
                work.hess[j * RESTART + j] = r;
                work.hess[(j + 1) * RESTART + j] = 0.0;
                work.gv[j + 1] = -s * work.gv[j];
                work.gv[j] *= c;
                used = j + 1;
                if work.gv[j + 1].abs() <= target || hn == 0.0 {
                    break;
                }
            }
            // y = H⁻¹ g (upper triangular), step += M V y.
            let mut y = [0.0; RESTART];
            for i in (0..used).rev() {
                let mut s = work.gv[i];
                for l in i + 1..used {
                    s -= work.hess[i * RESTART + l] * y[l];
                }
                let h = work.hess[i * RESTART + i];
                y[i] = if h != 0.0 { s / h } else { 0.0 };
            }
            tmp.iter_mut().for_each(|t| *t = [0.0; 2]);
            for (i, yi) in y.iter().enumerate().take(used) {
                for (t, v) in tmp.iter_mut().zip(&basis[i]) {
                    t[0] += yi * v[0];
                    t[1] += yi * v[1];
                }
            }
            for k in 0..n {
                let m = work.minv[k];
                work.step[k][0] += m[0] * tmp[k][0];
                work.step[k][1] += m[1] * tmp[k][1];
            }
            beta = work.gv[used].abs();
            if beta <= target {
                break;
            }
            // Restart: true residual rhs − A step.
            let step = std::mem::take(&mut work.step);
            self.apply_face(&step, work, &mut tmp);
            work.step = step;
            products += 1;
            for k in 0..n {
                basis[0][k] = [work.rhs[k][0] - tmp[k][0], work.rhs[k][1] - tmp[k][1]];
            }
            beta = dot(&basis[0], &basis[0]).sqrt();
        }
        work.basis = basis;
        work.tmp = tmp;
        products
    }
}
