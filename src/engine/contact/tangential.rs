//! Tangential contact on the grid, Kalker's exact (half-space) theory: steady rolling,
//! transient (non-steady) rolling with the previous traction carried along by the rolling
//! shift, and the Cattaneo shift problem.
//!
//! Owns the per-step constrained minimisation and the bookkeeping of the rolling state.
//! Must not: do IO, allocate per iteration, or iterate without a cap.
//!
//! Kinematics (Kalker 1990 §2.3, eq. 2.31; CONTACT user guide §3.2, "transient rolling"): the
//! wheel rolls towards +x over a distance Δq = V·Δt per step; material points move by −Δq in
//! contact coordinates, so the previous traction p′ seen at x comes from x + Δq. The slip of
//! the wheel relative to the rail per unit rolled distance is
//! `s(x) = w(x) + (u(x) − u″(x))/Δq`, `w = (ξ − φy, η + φx)`, `u = C p`, `u″ = C p″`,
//! `p″(x) = p′(x + Δq)` (linear interpolation between elements). Coulomb's law with bound
//! `g = µ p_n`: `|p| ≤ g`; `s = 0` where `|p| < g` (stick); `p = −g s/|s|` where sliding.
//! Steady rolling is the fixed point p′ = p with Δq = dx (CONTACT's steady discretisation).
//!
//! Solver: the step problem is the convex programme (Kalker's variational principle for a
//! quasi-identical pair, Kalker 1990 §5.2) `min ½ pᵀCp + pᵀ(Δq·w − C p″)` subject to
//! `|p_i| ≤ g_i`, whose KKT conditions are exactly the friction law above. It is solved
//! by an active-set Newton–CG on the face of the friction discs (stick elements free, slip
//! elements rotating along their circle with the disc curvature in the Hessian; see
//! `active_set_cg`), every product C·p by FFT; when the sets cycle (never seen in the tests)
//! accelerated projected gradient finishes the job (FISTA, Beck & Teboulle 2009, with
//! O'Donoghue & Candès 2015 gradient restart; step 1/L with L the largest eigenvalue of C from
//! its FFT symbol; also selectable as the reference, [`TangentialMethod::Fista`]). Both stop
//! on the same KKT residual relative to µN ([`TangentialOptions`]). Slip-velocity dependent
//! friction: an outer iteration on µ_i — damped fixed point for a falling law; for a rising
//! law (the friction modifier) a per-element secant–Newton step with the traction put on its
//! new circle (`rising_update`: the damped map diverges there). Measured
//! (tests/contact_solver.rs, 32×32 rolling steps, default tolerance 1e-4): 36 FFT products
//! per step against FISTA's 269 for longitudinal creepage, 55 against 260 with spin, forces within 1.3e-5 µN of FISTA at
//! tolerance 1e-9. Release, one core (`corrugation bench contact`): 24×16 step 0.50 ms,
//! 32×32 1.5 ms, 64×64 7.9 ms (FISTA at 1e-5 before: 32×32 5.1 ms, 64×64 30 ms).
//! Optional Jacobi preconditioning of that CG ([`TangentialOptions::jacobi`]; the
//! time-domain passage uses it): on its 16×16 rolling steps 12 instead of 29.5 FFT products
//! per step at tolerance 3e-3, levels within 1e-4 dB (tests/growth_time_domain.rs); on the
//! 32×30 tractcurv steady curve 15410 instead of 22432 products at 1e-6, forces within
//! 1e-4 µFn (tests/contact_tangential.rs).
//! (A plain active set with the Jacobi rotation `p_i = Π(−(∇f_i − c_ii p_i)/c_ii)` of slip
//! elements oscillated: the off-diagonal sum of the 1/ρ kernel exceeds its diagonal.)

mod steady;

pub use steady::{SpinOffset, SteadyMethod};

use super::grid::Grid;
use super::influence::TangentialInfluence;
use super::{
    ContactError, CreepForces, Creepage, Friction, Material, SPEED_RANGE_M_S, check_range,
};

/// Inner solver of the step problem (both solve the same convex programme; see module doc).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TangentialMethod {
    /// Active-set Newton–CG on the face of the friction discs (default); falls back to FISTA
    /// when the sets cycle.
    #[default]
    ActiveSetCg,
    /// Accelerated projected gradient with restart only (the reference, provably convergent).
    Fista,
}

/// Solver controls.
///
/// `tolerance` bounds the KKT residual of the step problem relative to µN:
/// `Σ_i |p_i − Π_i(p_i − ∇f_i / c_ii)| ΔA / Σ_i g_i ΔA`, where `Π_i` projects onto the friction
/// disc `|p| ≤ g_i = µ_i p_n,i`, `∇f = C p + b` is the slip times Δq and `c_ii` the
/// self-influence: the force, as a fraction of the traction bound µN, by which the elements
/// are away from their own optimum. Default 1e-4: on 32×32 rolling sequences (tractcurv at
/// ξ ≈ 1.2e-3, and the fastsim spin + lateral case) the forces then agree with FISTA at 1e-9
/// within 1.3e-5 µN at every step (tests/contact_solver.rs asserts 1e-4), far inside what the
/// Kalker linear limit (Fx ≈ 0.7 % of µN, tested to 1 %) needs; 1e-5 costs ~30 % more FFT
/// products for ~10× smaller force errors. For a time-domain passage, where the grid's
/// discretisation error (~1 % of µN) dominates, looser values trade accuracy for speed;
/// measured on the same 32×32 sequences against FISTA at 1e-9 (FFT products per step,
/// largest force error over µN; longitudinal / spin + lateral):
///
/// | tolerance | products | error | products (spin) | error (spin) |
/// |---|---|---|---|---|
/// | 1e-4 | 36 | 1.2e-5 | 53 | 9.7e-6 |
/// | 1e-3 | 25 | 3.3e-4 | 38 | 2.2e-4 |
/// | 3e-3 | 18 | 9.1e-4 | 31 | 7.9e-4 |
/// | 1e-2 | 13 | 8.5e-3 | 24 | 9.0e-3 | Caps: 20 000 inner iterations (FFT
/// products), 100 outer (friction) iterations (a rising law at partial slip needed up to ~60,
/// tests/contact_friction_rising.rs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TangentialOptions {
    pub tolerance: f64,
    pub max_iterations: usize,
    pub max_friction_iterations: usize,
    /// Minimum passes of the material through the grid for [`TangentialSolver::steady`].
    pub steady_passes: usize,
    /// Inner solver.
    pub method: TangentialMethod,
    /// Jacobi (diagonal) preconditioning of the active-set CG on the face: stick elements
    /// scaled by the self-influence, slip elements by the self-influence along their
    /// tangent plus the disc curvature λ/g, which is large where the traction bound g is
    /// small (the patch edges) and otherwise stalls the CG. Same KKT stopping test; off by
    /// default (the steady and linear-model callers keep the former path); the time-domain
    /// passage turns it on (passage_td `PostOptions`).
    pub jacobi: bool,
    /// Where [`TangentialSolver::steady`] evaluates the spin part of the rigid slip along x.
    pub spin_offset: SpinOffset,
    /// How [`TangentialSolver::steady`] reaches the steady state.
    pub steady_method: SteadyMethod,
}

impl Default for TangentialOptions {
    fn default() -> Self {
        TangentialOptions {
            tolerance: 1e-4,
            max_iterations: 20_000,
            max_friction_iterations: 100,
            steady_passes: 3,
            method: TangentialMethod::ActiveSetCg,
            jacobi: false,
            spin_offset: SpinOffset::ElementCentre,
            steady_method: SteadyMethod::Direct,
        }
    }
}

/// Element state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ElementState {
    /// No normal pressure.
    Exterior,
    /// Adhesion: no slip.
    Stick,
    /// Sliding at the traction bound.
    Slip,
}

/// The traction carried from one step to the next (material-fixed history).
#[derive(Debug, Clone, PartialEq)]
pub struct RollingState {
    /// Tangential traction of the previous step on the wheel [Pa], `[x, y]` per element.
    pub traction_pa: Vec<[f64; 2]>,
    /// Change of the previous step over its transported traction, p − p″ [Pa]: only a better
    /// initial guess for the next step (extrapolation), never part of the physics.
    pub increment_pa: Vec<[f64; 2]>,
}

impl RollingState {
    /// Zero traction (the bodies at rest, not yet rolled).
    pub fn at_rest(grid: &Grid) -> RollingState {
        RollingState {
            traction_pa: vec![[0.0; 2]; grid.len()],
            increment_pa: vec![[0.0; 2]; grid.len()],
        }
    }
}

/// Result of one tangential solve (steady or one transient step).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TangentialSolution {
    /// Traction on the wheel [Pa], `[x, y]` per element.
    pub traction_pa: Vec<[f64; 2]>,
    /// Local slip velocity of the wheel relative to the rail [m/s] (zero in stick).
    pub slip_velocity_m_s: Vec<[f64; 2]>,
    /// Element states.
    pub state: Vec<ElementState>,
    /// Local coefficient of friction used.
    pub mu: Vec<f64>,
    /// Forces on the wheel (moment about the grid origin).
    pub forces: CreepForces,
    /// Fraction of the contact area (p_n > 0) in slip.
    pub slip_fraction: f64,
    /// Frictional power Σ |p·ṡ| ΔA [W].
    pub frictional_power_w: f64,
    /// Total inner iterations: FFT products `C·p` (the unit of work of both inner solvers).
    pub iterations: usize,
    /// Final inner residual: the KKT measure of [`TangentialOptions`] (relative to µN).
    pub residual: f64,
    /// Inner solves in which the active-set method cycled and FISTA finished the job.
    pub fallbacks: usize,
    /// Outer (friction) iterations: inner solves with updated local µ (1 for Coulomb).
    pub friction_iterations: usize,
}

/// Planned tangential solver: influence spectra and FFT built once per grid and material.
#[derive(Debug, Clone)]
pub struct TangentialSolver {
    grid: Grid,
    influence: TangentialInfluence,
    options: TangentialOptions,
    bound: Vec<f64>,
    rhs: Vec<[f64; 2]>,
    shifted: Vec<[f64; 2]>,
    work_u: Vec<[f64; 2]>,
    /// `work_u` holds `C p` for the traction the inner solve returned (the active-set CG
    /// ends on an exact product), so the slip evaluation need not apply C again.
    u_is_exact: bool,
    y: Vec<[f64; 2]>,
    p_old: Vec<[f64; 2]>,
    grad: Vec<[f64; 2]>,
    guess: Vec<[f64; 2]>,
    cg_dir: Vec<[f64; 2]>,
    cg_res: Vec<[f64; 2]>,
    /// Inverse Jacobi preconditioner per element (the `jacobi` option).
    cg_minv: Vec<f64>,
    /// Per element: 0 exterior, 1 stick, 2 slip (active-set solver).
    kind: Vec<u8>,
    /// Disc curvature term λ/g of slip elements [m/Pa].
    curv: Vec<f64>,
    /// Rising friction: µ and slip speed of each element at the previous outer iteration
    /// (NaN where unknown), for the secant estimate of the slip's response to µ.
    mu_prev: Vec<f64>,
    v_prev: Vec<f64>,
    material: Material,
    /// Scratch of the direct steady solver (allocated on first use).
    steady_work: Option<Box<steady::SteadyWork>>,
}

impl TangentialSolver {
    /// Plans the solver for `grid` and `material`.
    pub fn plan(grid: &Grid, material: &Material) -> Result<TangentialSolver, ContactError> {
        material.validate()?;
        let grid = Grid::new(grid.nx, grid.ny, grid.dx_m, grid.dy_m, grid.x0_m, grid.y0_m)?;
        let n = grid.len();
        Ok(TangentialSolver {
            grid,
            influence: TangentialInfluence::plan(&grid, material),
            options: TangentialOptions::default(),
            bound: vec![0.0; n],
            rhs: vec![[0.0; 2]; n],
            shifted: vec![[0.0; 2]; n],
            work_u: vec![[0.0; 2]; n],
            u_is_exact: false,
            y: vec![[0.0; 2]; n],
            p_old: vec![[0.0; 2]; n],
            grad: vec![[0.0; 2]; n],
            guess: vec![[0.0; 2]; n],
            cg_dir: vec![[0.0; 2]; n],
            cg_res: vec![[0.0; 2]; n],
            cg_minv: vec![1.0; n],
            kind: vec![0; n],
            curv: vec![0.0; n],
            mu_prev: vec![f64::NAN; n],
            v_prev: vec![f64::NAN; n],
            material: *material,
            steady_work: None,
        })
    }

    /// Replaces the controls (tolerance in [1e-14, 1e-2], caps ≥ 1).
    pub fn with_options(mut self, options: TangentialOptions) -> Result<Self, ContactError> {
        check_range("tangential.tolerance", options.tolerance, 1e-14, 1e-2)?;
        for (field, v) in [
            ("tangential.max_iterations", options.max_iterations),
            (
                "tangential.max_friction_iterations",
                options.max_friction_iterations,
            ),
            ("tangential.steady_passes", options.steady_passes),
        ] {
            if v == 0 || v > 10_000_000 {
                return Err(ContactError::GridSize {
                    field,
                    value: v,
                    min: 1,
                    max: 10_000_000,
                });
            }
        }
        self.options = options;
        Ok(self)
    }

    /// The grid this solver was planned for.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// One transient rolling step over `shift_m` (Δq > 0): uses and updates `state`.
    pub fn step(
        &mut self,
        pressure_pa: &[f64],
        creepage: &Creepage,
        friction: &Friction,
        speed_m_s: f64,
        shift_m: f64,
        state: &mut RollingState,
    ) -> Result<TangentialSolution, ContactError> {
        let mut out = TangentialSolution::default();
        self.step_into(
            pressure_pa,
            creepage,
            friction,
            speed_m_s,
            shift_m,
            state,
            &mut out,
        )?;
        Ok(out)
    }

    /// As [`Self::step`], writing into `out` (its vectors are reused: no allocation after the
    /// first call). The hot path of the growth loop.
    #[allow(clippy::too_many_arguments)]
    pub fn step_into(
        &mut self,
        pressure_pa: &[f64],
        creepage: &Creepage,
        friction: &Friction,
        speed_m_s: f64,
        shift_m: f64,
        state: &mut RollingState,
        out: &mut TangentialSolution,
    ) -> Result<(), ContactError> {
        self.validate(pressure_pa, creepage, friction, speed_m_s, state)?;
        check_range("shift_m", shift_m, 1e-12, 1.0)?;
        if state.increment_pa.len() != state.traction_pa.len() {
            state.increment_pa = vec![[0.0; 2]; state.traction_pa.len()];
        }
        // Initial guess: transported traction plus the transported last increment (in a
        // steadily rolling contact the increment repeats; halves the iterations, see bench).
        transport_into(&self.grid, &state.increment_pa, shift_m, &mut self.guess);
        self.transport(&state.traction_pa, shift_m);
        for k in 0..self.guess.len() {
            self.guess[k][0] += self.shifted[k][0];
            self.guess[k][1] += self.shifted[k][1];
        }
        let guess = std::mem::take(&mut self.guess);
        let r = self.solve_core(
            pressure_pa,
            Rigid::Rolling(*creepage),
            friction,
            speed_m_s,
            shift_m,
            Some(&guess),
            out,
        );
        self.guess = guess;
        r?;
        for k in 0..out.traction_pa.len() {
            state.increment_pa[k] = [
                out.traction_pa[k][0] - self.shifted[k][0],
                out.traction_pa[k][1] - self.shifted[k][1],
            ];
        }
        state.traction_pa.clone_from(&out.traction_pa);
        Ok(())
    }

    /// Cattaneo shift (no rolling, T = 1 in CONTACT): the bodies are shifted rigidly by
    /// `shift_xy_m` from the previous state; slip velocities are per `duration_s`.
    pub fn shift(
        &mut self,
        pressure_pa: &[f64],
        shift_xy_m: [f64; 2],
        friction: &Friction,
        duration_s: f64,
        state: &mut RollingState,
    ) -> Result<TangentialSolution, ContactError> {
        let zero = Creepage::default();
        self.validate(pressure_pa, &zero, friction, 1.0, state)?;
        check_range("shift_xy_m[0]", shift_xy_m[0], -1.0, 1.0)?;
        check_range("shift_xy_m[1]", shift_xy_m[1], -1.0, 1.0)?;
        check_range("duration_s", duration_s, 1e-12, 1e6)?;
        self.shifted.clone_from(&state.traction_pa);
        let mut out = TangentialSolution::default();
        // Δq = 1 m with the rigid slip equal to the shift gives s·1 = shift + u − u′.
        self.solve_core(
            pressure_pa,
            Rigid::Shift(shift_xy_m),
            friction,
            1.0 / duration_s,
            1.0,
            None,
            &mut out,
        )?;
        state.traction_pa.clone_from(&out.traction_pa);
        Ok(out)
    }

    /// Steady rolling: by default ([`SteadyMethod::Direct`]) the steady equations solved as
    /// such from zero traction (`steady.rs`; see [`Self::steady_from`] for a warm start),
    /// otherwise by rolling from rest. The spin term follows [`TangentialOptions::spin_offset`].
    pub fn steady(
        &mut self,
        pressure_pa: &[f64],
        creepage: &Creepage,
        friction: &Friction,
        speed_m_s: f64,
    ) -> Result<TangentialSolution, ContactError> {
        match self.options.steady_method {
            SteadyMethod::Direct => {
                self.steady_from(pressure_pa, creepage, friction, speed_m_s, None)
            }
            SteadyMethod::RollFromRest => {
                self.steady_rolled(pressure_pa, creepage, friction, speed_m_s)
            }
        }
    }

    /// Steady rolling by rolling from rest ([`SteadyMethod::RollFromRest`]): the fixed point
    /// `p = T(p)` of the rolling step T with Δq = dx
    /// (CONTACT's steady discretisation), reached by rolling from rest. The error of the
    /// history leaves the contact only through the trailing edge, and the displacement field
    /// reaches beyond the contact, so convergence takes several passes of the material through
    /// the grid: `steady_passes·nx` steps at least (default 3: tractcurv at ξ = 1.2e-3 is then
    /// within 0.05 % of CONTACT), then until one step changes the traction by less than 1e-3
    /// of its maximum (cap: 2·nx more steps). A 2-D strip (ny = 1, logarithmic kernel)
    /// needs far more passes (the Carter test uses 40).
    fn steady_rolled(
        &mut self,
        pressure_pa: &[f64],
        creepage: &Creepage,
        friction: &Friction,
        speed_m_s: f64,
    ) -> Result<TangentialSolution, ContactError> {
        let mut state = RollingState::at_rest(&self.grid);
        self.validate(pressure_pa, creepage, friction, speed_m_s, &state)?;
        let dq = self.grid.dx_m;
        // The spin offset δ along x is a lateral creepage φ·δ.
        let creepage = &Creepage {
            lateral: creepage.lateral + creepage.spin_per_m * self.options.spin_offset.offset_m(dq),
            ..*creepage
        };
        let min_steps = self.options.steady_passes * self.grid.nx;
        let max_steps = min_steps + 2 * self.grid.nx;
        let mut out = TangentialSolution::default();
        let mut total_iterations = 0;
        let mut change = f64::INFINITY;
        for step in 1..=max_steps {
            self.transport(&state.traction_pa, dq);
            self.solve_core(
                pressure_pa,
                Rigid::Rolling(*creepage),
                friction,
                speed_m_s,
                dq,
                None,
                &mut out,
            )?;
            total_iterations += out.iterations;
            let mut diff: f64 = 0.0;
            let mut scale: f64 = 0.0;
            for (a, b) in out.traction_pa.iter().zip(&state.traction_pa) {
                diff = diff.max((a[0] - b[0]).hypot(a[1] - b[1]));
                scale = scale.max(a[0].hypot(a[1]));
            }
            change = diff / scale.max(1e-300);
            state.traction_pa.clone_from(&out.traction_pa);
            if step >= min_steps && change < 1e-3 {
                out.iterations = total_iterations;
                return Ok(out);
            }
        }
        Err(ContactError::NotConverged {
            solver: "steady tangential (rolling from rest)",
            iterations: max_steps,
            residual: change,
        })
    }

    fn validate(
        &self,
        pressure_pa: &[f64],
        creepage: &Creepage,
        friction: &Friction,
        speed_m_s: f64,
        state: &RollingState,
    ) -> Result<(), ContactError> {
        creepage.validate()?;
        friction.validate()?;
        check_range("speed_m_s", speed_m_s, SPEED_RANGE_M_S.0, SPEED_RANGE_M_S.1)?;
        let n = self.grid.len();
        for (field, len) in [
            ("pressure_pa", pressure_pa.len()),
            ("state.traction_pa", state.traction_pa.len()),
        ] {
            if len != n {
                return Err(ContactError::LengthMismatch {
                    field,
                    len,
                    expected: n,
                });
            }
        }
        for &p in pressure_pa {
            if !p.is_finite() || p < 0.0 {
                return Err(ContactError::OutOfRange {
                    field: "pressure_pa",
                    value: p,
                    min: 0.0,
                    max: f64::MAX,
                });
            }
        }
        for t in &state.traction_pa {
            if !t[0].is_finite() || !t[1].is_finite() {
                return Err(ContactError::NotFinite {
                    field: "state.traction_pa",
                    value: if t[0].is_finite() { t[1] } else { t[0] },
                });
            }
        }
        Ok(())
    }

    /// `shifted(x) = prev(x + Δq)`, linear interpolation, zero beyond the leading edge.
    fn transport(&mut self, prev: &[[f64; 2]], shift_m: f64) {
        let mut out = std::mem::take(&mut self.shifted);
        transport_into(&self.grid, prev, shift_m, &mut out);
        self.shifted = out;
    }

    /// Solves the step problem with the transported traction in `self.shifted`.
    #[allow(clippy::too_many_arguments)]
    fn solve_core(
        &mut self,
        pressure_pa: &[f64],
        rigid: Rigid,
        friction: &Friction,
        speed_m_s: f64,
        dq: f64,
        warm: Option<&[[f64; 2]]>,
        out: &mut TangentialSolution,
    ) -> Result<(), ContactError> {
        let n = self.grid.len();
        out.traction_pa.resize(n, [0.0; 2]);
        out.slip_velocity_m_s.resize(n, [0.0; 2]);
        out.state.resize(n, ElementState::Exterior);
        out.mu.resize(n, 0.0);
        // Right-hand side b = Δq·w − C p″.
        self.influence.apply(&self.shifted, &mut self.work_u);
        for j in 0..self.grid.ny {
            let y = self.grid.y(j);
            for i in 0..self.grid.nx {
                let x = self.grid.x(i);
                let k = j * self.grid.nx + i;
                let w = match rigid {
                    Rigid::Rolling(c) => [
                        (c.longitudinal - c.spin_per_m * y) * dq,
                        (c.lateral + c.spin_per_m * x) * dq,
                    ],
                    Rigid::Shift(s) => s,
                };
                self.rhs[k] = [w[0] - self.work_u[k][0], w[1] - self.work_u[k][1]];
            }
        }
        // Initial guess.
        match warm {
            Some(p) => out.traction_pa.copy_from_slice(p),
            None => out.traction_pa.copy_from_slice(&self.shifted),
        }
        let mu_static = friction.mu_static();
        for k in 0..n {
            out.mu[k] = mu_static;
        }
        let rising = friction.is_rising();
        if rising {
            // First µ of a rising law: the warm start's own traction ratio |p|/p_n within
            // [µ0, µ∞] (a rolled contact's sliding elements keep nearly their µ).
            let (lo, hi) = (friction.mu_min(), friction.mu_max());
            for k in 0..n {
                let pn = pressure_pa[k];
                if pn > 0.0 {
                    let t = out.traction_pa[k];
                    out.mu[k] = (norm2(t[0], t[1]) / pn).clamp(lo, hi);
                }
            }
            self.mu_prev.fill(f64::NAN);
            self.v_prev.fill(f64::NAN);
        }
        let mut last_worst = f64::INFINITY;
        let mut iterations = 0;
        let mut fallbacks = 0;
        let mut residual;
        let mut outer = 0;
        loop {
            for k in 0..n {
                self.bound[k] = out.mu[k] * pressure_pa[k];
            }
            let (it, res, fb) = self.inner(&mut out.traction_pa)?;
            iterations += it;
            fallbacks += fb;
            residual = res;
            // Slip from the converged traction: s·Δq = C p + b (C p is already in work_u
            // when the active-set CG converged: the same product of the same p, bit for bit).
            if !self.u_is_exact {
                self.influence.apply(&out.traction_pa, &mut self.work_u);
            }
            let mut mu_change: f64 = 0.0;
            for k in 0..n {
                let p = out.traction_pa[k];
                let g = self.bound[k];
                if pressure_pa[k] <= 0.0 {
                    out.state[k] = ElementState::Exterior;
                    out.slip_velocity_m_s[k] = [0.0; 2];
                    continue;
                }
                let sabs_p = p[0].hypot(p[1]);
                if sabs_p >= g * (1.0 - 1e-6) {
                    out.state[k] = ElementState::Slip;
                    let s = [
                        (self.work_u[k][0] + self.rhs[k][0]) / dq,
                        (self.work_u[k][1] + self.rhs[k][1]) / dq,
                    ];
                    // Keep the slip exactly opposite the traction (KKT), with its magnitude.
                    let mag = s[0].hypot(s[1]) * speed_m_s;
                    let dir = if sabs_p > 0.0 {
                        [-p[0] / sabs_p, -p[1] / sabs_p]
                    } else {
                        [0.0; 2]
                    };
                    out.slip_velocity_m_s[k] = [dir[0] * mag, dir[1] * mag];
                    if !friction.is_constant() && !rising {
                        let target = friction.mu_at(mag);
                        let new = 0.5 * (out.mu[k] + target);
                        mu_change = mu_change.max((new - out.mu[k]).abs());
                        out.mu[k] = new;
                    }
                } else {
                    out.state[k] = ElementState::Stick;
                    out.slip_velocity_m_s[k] = [0.0; 2];
                    if !friction.is_constant() && !rising && out.mu[k] != mu_static {
                        mu_change = mu_change.max((mu_static - out.mu[k]).abs());
                        out.mu[k] = mu_static;
                    }
                }
            }
            outer += 1;
            if rising {
                let mu_tol = self.rising_tolerance(friction);
                let worst =
                    self.rising_update(pressure_pa, friction, speed_m_s, dq, out, last_worst);
                if worst <= mu_tol {
                    break;
                }
                if outer >= self.options.max_friction_iterations {
                    return Err(ContactError::NotConverged {
                        solver: "tangential (rising slip-velocity dependent friction)",
                        iterations: outer,
                        residual: worst,
                    });
                }
                last_worst = worst;
                continue;
            }
            if friction.is_constant() || mu_change < 1e-6 * mu_static {
                break;
            }
            if outer >= self.options.max_friction_iterations {
                return Err(ContactError::NotConverged {
                    solver: "tangential (slip-velocity dependent friction)",
                    iterations: outer,
                    residual: mu_change,
                });
            }
        }
        self.summarise(out);
        out.iterations = iterations;
        out.residual = residual;
        out.fallbacks = fallbacks;
        out.friction_iterations = outer;
        Ok(())
    }

    /// Forces, moment about the grid origin, slip fraction and frictional power of `out`'s
    /// tractions, slip velocities and element states.
    pub(crate) fn summarise(&self, out: &mut TangentialSolution) {
        let area = self.grid.element_area_m2();
        let (mut fx, mut fy, mut mz, mut power) = (0.0, 0.0, 0.0, 0.0);
        let (mut a_con, mut a_slip) = (0.0, 0.0);
        for j in 0..self.grid.ny {
            let y = self.grid.y(j);
            for i in 0..self.grid.nx {
                let x = self.grid.x(i);
                let k = j * self.grid.nx + i;
                let p = out.traction_pa[k];
                fx += p[0] * area;
                fy += p[1] * area;
                mz += (x * p[1] - y * p[0]) * area;
                let v = out.slip_velocity_m_s[k];
                power += (p[0] * v[0] + p[1] * v[1]).abs() * area;
                match out.state[k] {
                    ElementState::Exterior => {}
                    ElementState::Stick => a_con += area,
                    ElementState::Slip => {
                        a_con += area;
                        a_slip += area;
                    }
                }
            }
        }
        out.forces = CreepForces {
            fx_n: fx,
            fy_n: fy,
            mz_nm: mz,
        };
        out.slip_fraction = if a_con > 0.0 { a_slip / a_con } else { 0.0 };
        out.frictional_power_w = power;
    }

    /// Outer tolerance of a rising law on |µ_i − µ(w_i)|: [`RISING_MU_TOLERANCE`] or 1e-2 of
    /// the inner tolerance, whichever is larger, times µ∞ (default 1e-6 µ∞; the time-domain
    /// passage's 3e-3 gives 3e-5 µ∞, far inside its grid's force error). Tighter than 1e-2
    /// stalls at partial slip: the inner solve moves the stick elements by its own tolerance
    /// whenever it re-solves, and µ′ (up to (µ∞ − µ0)/s_c) amplifies that slip noise.
    fn rising_tolerance(&self, friction: &Friction) -> f64 {
        (1e-2 * self.options.tolerance).max(RISING_MU_TOLERANCE) * friction.mu_max()
    }

    /// One outer update of a rising law's local µ (see [`RISING_MU_TOLERANCE`]); returns the
    /// largest |µ_i − µ(w_i)| over the contact before the update (stick: w = 0).
    ///
    /// The damped fixed point µ ← ½(µ + µ(w)) of the falling law diverges for a rising one on
    /// the grid: a sliding element's slip speed answers its own bound with `∂w/∂µ = −κ =
    /// −c·p_n·V/Δq` (c the influence of the traction on the slip displacement), and `µ′κ`
    /// reaches 10²–10³ (µ′(0) ≈ 2 s/m for the modifier, c_ii p_n V/Δq ≈ 10² m/s), so the plain
    /// map has slope −µ′κ. Instead each sliding element solves the scalar equation `µ =
    /// µ(max(0, w − κ (µ − µ_i)))` (strictly increasing residual for µ′ > 0: one root in [µ0,
    /// µ∞], found by [`rising_root`]), a Newton step on its own equation with the response κ
    /// taken as the secant of its last two iterates, clamped to [½ c_ii, L]·p_n V/Δq (c_ii the
    /// self-influence, L the largest eigenvalue of C: no traction pattern answers more
    /// strongly). With κ ≥ the true response the error contracts monotonically by µ′(κ −
    /// κ_true)/(1 + µ′κ) < 1, so when an iteration raises the largest residual all elements
    /// take κ = L (the safe step), and so does an element whose own residual rose. The sliding
    /// traction is put on its new circle (|p| = µ p_n) so that the next slip is that of the
    /// updated bound even when the inner solve, already within its tolerance, does not move; a
    /// stick element takes µ0 where its traction is within µ0 p_n, and is let down towards it
    /// otherwise (see the code).
    fn rising_update(
        &mut self,
        pressure_pa: &[f64],
        friction: &Friction,
        speed_m_s: f64,
        dq: f64,
        out: &mut TangentialSolution,
        last_worst: f64,
    ) -> f64 {
        let n = self.grid.len();
        let mu0 = friction.mu_static();
        let mut worst: f64 = 0.0;
        for k in 0..n {
            match out.state[k] {
                ElementState::Slip => {
                    let w = out.slip_velocity_m_s[k];
                    worst = worst.max((out.mu[k] - friction.mu_at(norm2(w[0], w[1]))).abs());
                }
                ElementState::Stick => {
                    // Stick needs |p| ≤ µ0 p_n (no slip, so µ = µ(0)); within it the bound
                    // is inactive and µ0 replaces it as is. Beyond it the element must slide.
                    let t = out.traction_pa[k];
                    let mu_a = norm2(t[0], t[1]) / pressure_pa[k];
                    if mu_a <= mu0 {
                        out.mu[k] = mu0;
                    } else {
                        worst = worst.max(mu_a - mu0);
                    }
                }
                ElementState::Exterior => {}
            }
        }
        if worst <= self.rising_tolerance(friction) {
            return worst;
        }
        let safe = worst > last_worst;
        let gain = speed_m_s / dq;
        let diag =
            0.5 * (self.influence.diagonal_m_per_pa[0] + self.influence.diagonal_m_per_pa[1]);
        let lip = self.influence.lipschitz_m_per_pa;
        for k in 0..n {
            let pn = pressure_pa[k];
            match out.state[k] {
                ElementState::Slip => {
                    let w = out.slip_velocity_m_s[k];
                    let v = norm2(w[0], w[1]);
                    let mu_k = out.mu[k];
                    let (k_lo, k_hi) = (0.5 * diag * pn * gain, lip * pn * gain);
                    let mut kappa = k_hi;
                    // The element's own residual did not fall: its secant is not trusted.
                    let own_safe = self.v_prev[k].is_finite()
                        && (mu_k - friction.mu_at(v)).abs()
                            > (self.mu_prev[k] - friction.mu_at(self.v_prev[k])).abs();
                    if !safe && !own_safe && self.v_prev[k].is_finite() {
                        let dm = mu_k - self.mu_prev[k];
                        // A secant over a round-off sized step is noise: keep the safe κ.
                        if dm.abs() > 1e-9 * friction.mu_max() {
                            let secant = -(v - self.v_prev[k]) / dm;
                            if secant.is_finite() {
                                kappa = secant.clamp(k_lo, k_hi);
                            }
                        }
                    }
                    let new = rising_root(friction, v, mu_k, kappa);
                    self.mu_prev[k] = mu_k;
                    self.v_prev[k] = v;
                    let t = out.traction_pa[k];
                    let a = norm2(t[0], t[1]);
                    if a > 0.0 {
                        let f = new * pn / a;
                        out.traction_pa[k] = [t[0] * f, t[1] * f];
                    }
                    out.mu[k] = new;
                }
                ElementState::Stick => {
                    // An element sticking above µ0 p_n slides once its bound falls below
                    // |p| = µ_a p_n, at w ≈ κ (µ_a − µ): the same scalar equation with w = 0
                    // at µ_a with the element's own response (κ = c_ii p_n V/Δq: the safe L
                    // let it down by ~4 % per iteration, dropping it to µ0 made boundary
                    // elements flip between stick and slip).
                    let t = out.traction_pa[k];
                    let mu_a = norm2(t[0], t[1]) / pn;
                    if mu_a > mu0 {
                        out.mu[k] = rising_root(friction, 0.0, mu_a, diag * pn * gain);
                    }
                    self.mu_prev[k] = f64::NAN;
                    self.v_prev[k] = f64::NAN;
                }
                ElementState::Exterior => {}
            }
        }
        worst
    }

    /// The inner solve of `min ½pᵀCp + pᵀb, |p_i| ≤ bound_i` from the warm start `p`:
    /// active-set CG, with FISTA from its end point when the active set cycles.
    /// Returns (FFT products, KKT residual relative to µN).
    fn inner(&mut self, p: &mut [[f64; 2]]) -> Result<(usize, f64, usize), ContactError> {
        self.u_is_exact = false;
        match self.options.method {
            TangentialMethod::Fista => {
                let (it, res) = self.fista(p)?;
                Ok((it, res, 0))
            }
            TangentialMethod::ActiveSetCg => {
                let (applies, residual, converged) = self.active_set_cg(p);
                if converged {
                    Ok((applies, residual, 0))
                } else {
                    let (more, residual) = self.fista(p)?;
                    Ok((applies + more, residual, 1))
                }
            }
        }
    }

    /// Active-set Newton–CG on the face of the friction discs (after Kalker 1990 §5.4's split
    /// into an adhesion area, where the slip vanishes, and a slip area, where the traction
    /// lies on the bound opposite the slip; the linear solves by CG as Polonsky & Keer 1999
    /// for the normal problem). Each round:
    /// 1. with `∇f = C p + b` (slip × Δq): an element on its bound with `λ = −∇f·p̂ > 0`
    ///    slips, every other loaded element sticks; the KKT residual (see
    ///    [`TangentialOptions`]) is checked;
    /// 2. CG on the quadratic model of the face: stick elements move freely, slip elements
    ///    along their tangent `t = p̂⊥` with the curvature term `λ/g` of the disc (the Hessian
    ///    of the Lagrangian), i.e. `(P C P + diag(λ/g)) Δ = −P ∇f`, solved inexactly (to 0.3 of
    ///    the current residual, at least 0.3·tolerance);
    /// 3. slip elements are put back on their circle (retraction), stick elements outside
    ///    their disc onto it, and `u = C p` is recomputed exactly.
    ///
    /// The rotation of the slip tractions is thus a Newton step, not the Jacobi update
    /// `p_i = Π(−(∇f_i − c_ii p_i)/c_ii)`, which oscillates with the 1/ρ kernel (its
    /// off-diagonal sum exceeds the diagonal). Returns (FFT products, residual, converged);
    /// not converged (60 rounds, or the iteration cap) leaves the point in `p` for FISTA.
    fn active_set_cg(&mut self, p: &mut [[f64; 2]]) -> (usize, f64, bool) {
        const MAX_ROUNDS: usize = 60;
        const FORCING: f64 = 0.3;
        const EXTERIOR: u8 = 0;
        const STICK: u8 = 1;
        const SLIP: u8 = 2;
        let n = self.grid.len();
        let area = self.grid.element_area_m2();
        let d = 0.5 * (self.influence.diagonal_m_per_pa[0] + self.influence.diagonal_m_per_pa[1]);
        let gsum: f64 = self.bound.iter().sum::<f64>() * area;
        if gsum <= 0.0 {
            p.iter_mut().for_each(|v| *v = [0.0; 2]);
            return (0, 0.0, true);
        }
        let tol = self.options.tolerance;
        // Residual scale: Σ|Δp| ΔA / Σ g ΔA.
        let scale = area / gsum;
        for k in 0..n {
            p[k] = project(p[k], self.bound[k]);
        }
        // u = C p in work_u; CG products in grad; tangents in y.
        self.influence.apply(p, &mut self.work_u);
        let mut applies = 1usize;
        let mut residual = f64::INFINITY;
        for _round in 0..MAX_ROUNDS {
            // 1. Sets, tangents, curvature and the KKT residual.
            let mut res = 0.0;
            for k in 0..n {
                let g = self.bound[k];
                if g <= 0.0 {
                    self.kind[k] = EXTERIOR;
                    continue;
                }
                let gr = [
                    self.work_u[k][0] + self.rhs[k][0],
                    self.work_u[k][1] + self.rhs[k][1],
                ];
                let pk = p[k];
                let q = project([pk[0] - gr[0] / d, pk[1] - gr[1] / d], g);
                res += norm2(q[0] - pk[0], q[1] - pk[1]);
                let a = norm2(pk[0], pk[1]);
                let lambda = if a > 0.0 {
                    -(gr[0] * pk[0] + gr[1] * pk[1]) / a
                } else {
                    0.0
                };
                if a >= g * (1.0 - 1e-9) && lambda > 0.0 {
                    self.kind[k] = SLIP;
                    self.y[k] = [-pk[1] / a, pk[0] / a];
                    self.curv[k] = lambda / g;
                } else {
                    self.kind[k] = STICK;
                }
            }
            residual = res * scale;
            if residual < tol {
                // work_u = C p for this p (computed at the start or in step 3 below).
                self.u_is_exact = true;
                return (applies, residual, true);
            }
            if applies >= self.options.max_iterations {
                return (applies, residual, false);
            }
            // 2. CG on the face: r = −P ∇f (preconditioned: z = M⁻¹ r, rr = r·z).
            if self.options.jacobi {
                let [dxx, dyy] = self.influence.diagonal_m_per_pa;
                for k in 0..n {
                    self.cg_minv[k] = match self.kind[k] {
                        STICK => 2.0 / (dxx + dyy),
                        SLIP => {
                            let t = self.y[k];
                            1.0 / (dxx * t[0] * t[0] + dyy * t[1] * t[1] + self.curv[k])
                        }
                        _ => 0.0,
                    };
                }
            } else {
                self.cg_minv.fill(1.0);
            }
            let mut rr = 0.0;
            for k in 0..n {
                let gr = [
                    self.work_u[k][0] + self.rhs[k][0],
                    self.work_u[k][1] + self.rhs[k][1],
                ];
                let r = match self.kind[k] {
                    STICK => [-gr[0], -gr[1]],
                    SLIP => {
                        let t = self.y[k];
                        let c = -(gr[0] * t[0] + gr[1] * t[1]);
                        [c * t[0], c * t[1]]
                    }
                    _ => [0.0; 2],
                };
                self.cg_res[k] = r;
                let mk = self.cg_minv[k];
                self.cg_dir[k] = [mk * r[0], mk * r[1]];
                rr += mk * (r[0] * r[0] + r[1] * r[1]);
            }
            if rr > 0.0 {
                let target = (0.3 * tol).max(FORCING * residual);
                loop {
                    self.influence.apply(&self.cg_dir, &mut self.grad);
                    applies += 1;
                    // A·dir = P(C dir) + (λ/g) dir on the slip elements.
                    let mut dw = 0.0;
                    for k in 0..n {
                        match self.kind[k] {
                            STICK => {}
                            SLIP => {
                                let t = self.y[k];
                                let w = self.grad[k];
                                let c = w[0] * t[0] + w[1] * t[1];
                                let cd = self.curv[k];
                                let dk = self.cg_dir[k];
                                self.grad[k] = [c * t[0] + cd * dk[0], c * t[1] + cd * dk[1]];
                            }
                            _ => self.grad[k] = [0.0; 2],
                        }
                        dw += self.cg_dir[k][0] * self.grad[k][0]
                            + self.cg_dir[k][1] * self.grad[k][1];
                    }
                    if dw <= 0.0 {
                        break;
                    }
                    let alpha = rr / dw;
                    let (mut rr_new, mut rabs) = (0.0, 0.0);
                    for k in 0..n {
                        if self.kind[k] == EXTERIOR {
                            continue;
                        }
                        p[k][0] += alpha * self.cg_dir[k][0];
                        p[k][1] += alpha * self.cg_dir[k][1];
                        let r = &mut self.cg_res[k];
                        r[0] -= alpha * self.grad[k][0];
                        r[1] -= alpha * self.grad[k][1];
                        rr_new += self.cg_minv[k] * (r[0] * r[0] + r[1] * r[1]);
                        rabs += norm2(r[0], r[1]);
                    }
                    let beta = rr_new / rr;
                    rr = rr_new;
                    for k in 0..n {
                        let mk = self.cg_minv[k];
                        self.cg_dir[k][0] = mk * self.cg_res[k][0] + beta * self.cg_dir[k][0];
                        self.cg_dir[k][1] = mk * self.cg_res[k][1] + beta * self.cg_dir[k][1];
                    }
                    // The residual in the KKT measure (traction-equivalent r/c_ii).
                    if rabs / d * scale < target || applies >= self.options.max_iterations {
                        break;
                    }
                }
            }
            // 3. Retraction onto the circles, projection onto the discs, exact u.
            for k in 0..n {
                match self.kind[k] {
                    SLIP => {
                        let a = norm2(p[k][0], p[k][1]);
                        if a > 0.0 {
                            let g = self.bound[k];
                            p[k] = [p[k][0] * g / a, p[k][1] * g / a];
                        }
                    }
                    STICK => p[k] = project(p[k], self.bound[k]),
                    _ => {}
                }
            }
            self.influence.apply(p, &mut self.work_u);
            applies += 1;
        }
        (applies, residual, false)
    }

    /// FISTA with gradient restart on `min ½pᵀCp + pᵀb, |p_i| ≤ bound_i`; `p` is the warm
    /// start and the result. Stops on the KKT measure of [`TangentialOptions`] evaluated at
    /// the extrapolated point with step 1/L (rescaled by L/c_ii to the local step).
    fn fista(&mut self, p: &mut [[f64; 2]]) -> Result<(usize, f64), ContactError> {
        let n = self.grid.len();
        let step = 1.0 / self.influence.lipschitz_m_per_pa;
        let gsum: f64 = self.bound.iter().sum::<f64>() * self.grid.element_area_m2();
        let d = 0.5 * (self.influence.diagonal_m_per_pa[0] + self.influence.diagonal_m_per_pa[1]);
        let scale = self.grid.element_area_m2() / gsum * self.influence.lipschitz_m_per_pa / d;
        if gsum <= 0.0 {
            p.iter_mut().for_each(|v| *v = [0.0; 2]);
            return Ok((0, 0.0));
        }
        for k in 0..n {
            p[k] = project(p[k], self.bound[k]);
        }
        self.y.copy_from_slice(p);
        self.p_old.copy_from_slice(p);
        let mut t = 1.0_f64;
        let mut residual = f64::INFINITY;
        for iter in 1..=self.options.max_iterations {
            self.influence.apply(&self.y, &mut self.grad);
            let mut change: f64 = 0.0;
            let mut restart_dot = 0.0;
            for k in 0..n {
                let yk = self.y[k];
                let trial = [
                    yk[0] - step * (self.grad[k][0] + self.rhs[k][0]),
                    yk[1] - step * (self.grad[k][1] + self.rhs[k][1]),
                ];
                let pk = project(trial, self.bound[k]);
                change += norm2(pk[0] - yk[0], pk[1] - yk[1]);
                restart_dot += (yk[0] - pk[0]) * (pk[0] - self.p_old[k][0])
                    + (yk[1] - pk[1]) * (pk[1] - self.p_old[k][1]);
                p[k] = pk;
            }
            residual = change * scale;
            if residual < self.options.tolerance {
                return Ok((iter, residual));
            }
            if restart_dot > 0.0 {
                t = 1.0;
            }
            let t_new = 0.5 * (1.0 + (1.0 + 4.0 * t * t).sqrt());
            let beta = (t - 1.0) / t_new;
            for k in 0..n {
                let pk = p[k];
                let po = self.p_old[k];
                self.y[k] = [
                    pk[0] + beta * (pk[0] - po[0]),
                    pk[1] + beta * (pk[1] - po[1]),
                ];
                self.p_old[k] = pk;
            }
            t = t_new;
        }
        Err(ContactError::NotConverged {
            solver: "tangential (FISTA)",
            iterations: self.options.max_iterations,
            residual,
        })
    }
}

/// Smallest outer tolerance of a rising friction law, as a fraction of µ∞: every sliding
/// element's µ equals the law at its own slip speed, and every stick element's the static µ0,
/// within max(this, 1e-2 × the inner tolerance) of µ∞ (tests/contact_friction_rising.rs checks
/// 1e-9 at inner tolerance 1e-7: 1e-9 µ∞). The slip is evaluated from the exact product C·p of the
/// traction the bounds were applied to, so this is reachable even where the inner solve,
/// already within its own tolerance, does not move.
pub const RISING_MU_TOLERANCE: f64 = 1e-10;

/// Root of `h(µ) = µ − µ(max(0, w − κ (µ − µ_k))) = 0` on [µ_min, µ_max] for a rising law: h
/// is strictly increasing (h′ = 1 + κ µ′ ≥ 1), h(µ_min) ≤ 0 ≤ h(µ_max). Newton from µ_k kept
/// inside a shrinking bracket (bisection when a step leaves it), to 1e-15 µ_max; at most 100
/// steps (bisection alone halves the bracket to 1e-30 within them).
fn rising_root(friction: &Friction, w: f64, mu_k: f64, kappa: f64) -> f64 {
    let (mut lo, mut hi) = (friction.mu_min(), friction.mu_max());
    let tol = 1e-15 * hi;
    let mut mu = mu_k.clamp(lo, hi);
    for _ in 0..100 {
        let slip = w - kappa * (mu - mu_k);
        let (law, slope) = if slip > 0.0 {
            (friction.mu_at(slip), friction.slope_s_per_m(slip))
        } else {
            (friction.mu_static(), 0.0)
        };
        let h = mu - law;
        if h > 0.0 {
            hi = mu;
        } else if h < 0.0 {
            lo = mu;
        } else {
            return mu;
        }
        let mut next = mu - h / (1.0 + kappa * slope);
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        if (next - mu).abs() <= tol || hi - lo <= tol {
            return next;
        }
        mu = next;
    }
    mu
}

#[derive(Debug, Clone, Copy)]
enum Rigid {
    Rolling(Creepage),
    Shift([f64; 2]),
}

/// `sqrt(x² + y²)` without `hypot`'s overflow guard, which costs as much as an FFT product
/// per sweep here; tractions (≤ 1e10 Pa) and displacements (≤ 1 m) square far inside f64.
#[inline]
fn norm2(x: f64, y: f64) -> f64 {
    (x * x + y * y).sqrt()
}

/// Projection onto the disc |p| ≤ g.
fn project(p: [f64; 2], g: f64) -> [f64; 2] {
    let a = norm2(p[0], p[1]);
    if a <= g {
        p
    } else if a > 0.0 {
        [p[0] * g / a, p[1] * g / a]
    } else {
        [0.0; 2]
    }
}

/// `out(x) = prev(x + Δq)` on the grid rows, linear interpolation, zero beyond the grid.
fn transport_into(grid: &Grid, prev: &[[f64; 2]], shift_m: f64, out: &mut [[f64; 2]]) {
    let (nx, ny) = (grid.nx, grid.ny);
    let s = shift_m / grid.dx_m;
    let k = s.floor();
    let f = s - k;
    let k = k as isize;
    for j in 0..ny {
        for i in 0..nx {
            let src = i as isize + k;
            let get = |c: isize| -> [f64; 2] {
                if c >= 0 && (c as usize) < nx {
                    prev[j * nx + c as usize]
                } else {
                    [0.0; 2]
                }
            };
            let (a, b) = (get(src), get(src + 1));
            out[j * nx + i] = [(1.0 - f) * a[0] + f * b[0], (1.0 - f) * a[1] + f * b[1]];
        }
    }
}
