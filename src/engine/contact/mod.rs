//! Wheel–rail contact mechanics (issue 2, DESIGN.md §3.2–3.3).
//!
//! Owns: the shared contact types ([`Material`], [`Creepage`], [`CreepForces`],
//! [`ContactError`]), Hertz ellipses ([`hertz`]), Kalker's linear coefficients ([`kalker`]),
//! the fast saturating law ([`polach`]) and FASTSIM ([`fastsim`]); the non-Hertzian normal and
//! exact tangential solvers on a grid, and Archard wear per element.
//!
//! Must not: do IO, read clocks, print, or panic on user data. Everything is SI inside
//! (m, N, Pa, rad); CONTACT's mm/N/MPa are converted at the boundary (CLI, tests).
//!
//! # The per-position path along the rail (plan once, solve many)
//!
//! ```text
//! let grid   = Grid::centred(32, 32, half_x_m, half_y_m)?;         // potential contact area
//! let mut ns = NormalSolver::plan(&grid, &material)?;               // FFT of C_zz, once
//! let mut ts = TangentialSolver::plan(&grid, &material)?;           // FFT of C_xx/C_xy/C_yy, once
//! let mut state = RollingState::at_rest(&grid);                     // carried traction
//! let (mut p, mut t, mut dz) = (vec![0.0; grid.len()], TangentialSolution::default(), vec![0.0; grid.len()]);
//! for each position along the rail (step Δq = V·Δt):
//!     let h = grid.gap_from_surfaces(&wheel_z, &rail_z)?;           // or quadratic_gap + roughness
//!     ns.solve_into(&h, Load::Force(n), &mut p, true)?;             // warm start from last position
//!     ts.step_into(&p, &creepage, &friction, v, dq, &mut state, &mut t)?;
//!     wear::archard_depth(&p, &t.slip_velocity_m_s, dq / v, &law, &mut dz)?;   // per element
//! ```
//! Nothing allocates inside the loop after the first call. The grid is fixed to the contact
//! (x along rolling, leading edge at +x); the rail point under element (i, j) at a step is at
//! rail position `x_contact + x_i`.
//!
//! Sign convention (CONTACT's, DESIGN.md §8): creepage is the rigid slip of the wheel (body 1)
//! relative to the rail over the rolling speed; forces and moment act on the wheel; in the
//! linear limit `fx = −G·a·b·C11·ξ`.

// Grid solvers walk several parallel per-element arrays by index; iterator zips of four or
// five slices would hide the physics.
#![allow(clippy::needless_range_loop)]

pub mod fastsim;
pub mod grid;
pub mod hertz;
pub mod influence;
pub mod kalker;
pub mod normal;
pub mod polach;
pub mod tangential;
pub mod wear;
pub mod wheelset;

/// Elastic constants of the wheel–rail pair, combined: both bodies are the same steel, so the
/// pair is quasi-identical (no coupling between normal and tangential problems, Kalker 1990 §1.4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    /// Shear modulus G of each body [Pa]. Range (0, 1e13).
    pub shear_modulus_pa: f64,
    /// Poisson's ratio ν of each body [-]. Range [0, 0.5].
    pub poisson: f64,
}

impl Material {
    /// Rail/wheel steel as in CONTACT's examples (`fastsim.inp`, `tractcurv.inp`):
    /// G = 82 GPa, ν = 0.28 (E = 2G(1+ν) = 210 GPa, the usual value for rail steel).
    pub const STEEL: Material = Material {
        shear_modulus_pa: 82.0e9,
        poisson: 0.28,
    };

    /// A validated material.
    pub fn new(shear_modulus_pa: f64, poisson: f64) -> Result<Self, ContactError> {
        let m = Material {
            shear_modulus_pa,
            poisson,
        };
        m.validate()?;
        Ok(m)
    }

    /// Checks ranges: G in (0, 1e13) Pa, ν in [0, 0.5].
    pub fn validate(&self) -> Result<(), ContactError> {
        check_range(
            "material.shear_modulus_pa",
            self.shear_modulus_pa,
            1.0,
            1e13,
        )?;
        check_range("material.poisson", self.poisson, 0.0, 0.5)?;
        Ok(())
    }

    /// Combined plane-strain modulus of two identical bodies,
    /// E* = E / (2(1−ν²)) = G / (1−ν) (published-tables.md §2.2).
    pub fn e_star_pa(&self) -> f64 {
        self.shear_modulus_pa / (1.0 - self.poisson)
    }
}

/// Creepages of the wheel relative to the rail (CONTACT's ξ, η, φ).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Creepage {
    /// Longitudinal creepage ξ [-] (rolling direction x). Range [−1, 1].
    pub longitudinal: f64,
    /// Lateral creepage η [-]. Range [−1, 1].
    pub lateral: f64,
    /// Spin creepage φ [1/m]. Range [−1e4, 1e4].
    pub spin_per_m: f64,
}

impl Creepage {
    /// Checks ranges and finiteness.
    pub fn validate(&self) -> Result<(), ContactError> {
        check_range("creepage.longitudinal", self.longitudinal, -1.0, 1.0)?;
        check_range("creepage.lateral", self.lateral, -1.0, 1.0)?;
        check_range("creepage.spin_per_m", self.spin_per_m, -1e4, 1e4)?;
        Ok(())
    }
}

/// Creep forces and spin moment acting on the wheel (body 1), CONTACT's convention.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CreepForces {
    /// Longitudinal force [N].
    pub fx_n: f64,
    /// Lateral force [N].
    pub fy_n: f64,
    /// Spin moment about the contact normal through the ellipse centre [N·m].
    pub mz_nm: f64,
}

/// Errors of the contact module. Each names the offending field and its allowed range, or
/// carries the residual of a solver that did not converge.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ContactError {
    /// A scalar input lies outside its allowed range.
    #[error("{field} = {value} is outside the allowed range [{min}, {max}]")]
    OutOfRange {
        field: &'static str,
        value: f64,
        min: f64,
        max: f64,
    },
    /// A scalar input is NaN or infinite.
    #[error("{field} is not a finite number ({value})")]
    NotFinite { field: &'static str, value: f64 },
    /// A grid dimension is outside the allowed range.
    #[error("grid {field} = {value} is outside the allowed range [{min}, {max}]")]
    GridSize {
        field: &'static str,
        value: usize,
        min: usize,
        max: usize,
    },
    /// An array does not have the length the grid requires.
    #[error("{field} has {len} values, the grid needs {expected}")]
    LengthMismatch {
        field: &'static str,
        len: usize,
        expected: usize,
    },
    /// The bodies do not touch anywhere on the grid for the prescribed approach / load.
    #[error("no contact: {reason}")]
    NoContact { reason: &'static str },
    /// An iterative solver stopped at its iteration cap.
    #[error("{solver} did not converge in {iterations} iterations (residual {residual:e})")]
    NotConverged {
        solver: &'static str,
        iterations: usize,
        residual: f64,
    },
}

/// Rejects NaN/∞ and values outside `[min, max]`, naming `field`.
pub(crate) fn check_range(
    field: &'static str,
    value: f64,
    min: f64,
    max: f64,
) -> Result<(), ContactError> {
    if !value.is_finite() {
        return Err(ContactError::NotFinite { field, value });
    }
    if value < min || value > max {
        return Err(ContactError::OutOfRange {
            field,
            value,
            min,
            max,
        });
    }
    Ok(())
}

/// Coefficient of friction: constant, or depending on the slip speed in Polach's exponential
/// form `µ(w) = µ0·[(1−A)·exp(−B·w) + A]` (Polach 2005, *Wear* 258, eq. 19), where `w` is the
/// magnitude of the local (or global) slip velocity [m/s]. CONTACT's equivalent form is
/// `µ = µ_kin + µ_exp·exp(−w/s_h)` with `µ_kin = Aµ0`, `µ_exp = (1−A)µ0`, `s_h = 1/B`.
///
/// A < 1 is Polach's falling (dry-rail) law; A > 1 the same function rising from µ0 to Aµ0,
/// the friction modifier's positive characteristic (`bogie::curving::FrictionLaw::
/// contact_friction` gives µ0 = rµ∞, A = 1/r, B = 1/s_c, so that one variant and one formula
/// carry both signs of µ′ and the curving law's Polach form is this function to 1e-14,
/// tests/curving_friction_law.rs). The grid solvers bracket the local µ between
/// [`Friction::mu_min`] and [`Friction::mu_max`], whichever end µ0 is, and the exact
/// tangential solver iterates a rising law with its own update (`tangential.rs`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Friction {
    /// Coulomb friction, µ in (0, 2].
    Constant(f64),
    /// Polach's exponential friction, falling (A < 1) or rising (A > 1).
    PolachExponential {
        /// Coefficient µ0 at zero slip (static), (0, 2].
        mu_static: f64,
        /// Ratio A = µ∞/µ0 of the coefficient at developed sliding to the static one,
        /// [1e-6, 20] with µ∞ = Aµ0 ≤ 2: A ≤ 1 Polach's falling law, A > 1 rising; 20 is the
        /// curving law's smallest r = µ0/µ∞ = 0.05 (`FrictionLaw`, the modifier's range in
        /// effects.rs `friction_modifier`).
        a_ratio: f64,
        /// Rate B [s/m], [0, 1e3] (1/B the slip speed over which µ passes from µ0 to µ∞).
        b_s_per_m: f64,
    },
}

/// Largest A = µ∞/µ0 accepted (see [`Friction::PolachExponential`]).
pub const MAX_FRICTION_RATIO: f64 = 20.0;

impl Friction {
    /// Checks ranges (see the variant docs).
    pub fn validate(&self) -> Result<(), ContactError> {
        match *self {
            Friction::Constant(mu) => check_range("friction.mu", mu, 1e-6, 2.0),
            Friction::PolachExponential {
                mu_static,
                a_ratio,
                b_s_per_m,
            } => {
                check_range("friction.mu_static", mu_static, 1e-6, 2.0)?;
                check_range(
                    "friction.a_ratio",
                    a_ratio,
                    1e-6,
                    MAX_FRICTION_RATIO.min(2.0 / mu_static),
                )?;
                check_range("friction.b_s_per_m", b_s_per_m, 0.0, 1e3)
            }
        }
    }

    /// From CONTACT's exponential form (`µ_kin`, `µ_exp`, `s_h` in m/s).
    pub fn from_contact_exponential(mu_kin: f64, mu_exp: f64, sh_m_s: f64) -> Friction {
        let mu_static = mu_kin + mu_exp;
        Friction::PolachExponential {
            mu_static,
            a_ratio: mu_kin / mu_static,
            b_s_per_m: 1.0 / sh_m_s,
        }
    }

    /// µ at a slip speed [m/s].
    pub fn mu_at(&self, slip_speed_m_s: f64) -> f64 {
        match *self {
            Friction::Constant(mu) => mu,
            Friction::PolachExponential {
                mu_static,
                a_ratio,
                b_s_per_m,
            } => {
                mu_static * ((1.0 - a_ratio) * (-b_s_per_m * slip_speed_m_s.abs()).exp() + a_ratio)
            }
        }
    }

    /// dµ/dw at a slip speed w ≥ 0 [s/m]: µ0 (A − 1) B e^(−Bw) (0 for Coulomb).
    pub fn slope_s_per_m(&self, slip_speed_m_s: f64) -> f64 {
        match *self {
            Friction::Constant(_) => 0.0,
            Friction::PolachExponential {
                mu_static,
                a_ratio,
                b_s_per_m,
            } => {
                mu_static * (a_ratio - 1.0) * b_s_per_m * (-b_s_per_m * slip_speed_m_s.abs()).exp()
            }
        }
    }

    /// Static (zero-slip) coefficient.
    pub fn mu_static(&self) -> f64 {
        self.mu_at(0.0)
    }

    /// Coefficient at developed sliding (infinite slip speed), Aµ0.
    pub fn mu_kinetic(&self) -> f64 {
        match *self {
            Friction::Constant(mu) => mu,
            Friction::PolachExponential {
                mu_static, a_ratio, ..
            } => mu_static * a_ratio,
        }
    }

    /// Lowest coefficient over all slip speeds: min(µ0, Aµ0) (the kinetic one for a falling
    /// law, the static one for a rising law).
    pub fn mu_min(&self) -> f64 {
        self.mu_static().min(self.mu_kinetic())
    }

    /// Highest coefficient over all slip speeds: max(µ0, Aµ0).
    pub fn mu_max(&self) -> f64 {
        self.mu_static().max(self.mu_kinetic())
    }

    /// True when µ does not depend on slip speed.
    pub fn is_constant(&self) -> bool {
        self.mu_min() == self.mu_max()
    }

    /// True when µ rises with the slip speed (A > 1 and B > 0: a positive characteristic).
    pub fn is_rising(&self) -> bool {
        match *self {
            Friction::Constant(_) => false,
            Friction::PolachExponential {
                a_ratio, b_s_per_m, ..
            } => a_ratio > 1.0 && b_s_per_m > 0.0,
        }
    }
}

/// Range of rolling speed accepted [m/s]: 1 mm/s to 200 m/s.
pub const SPEED_RANGE_M_S: (f64, f64) = (1e-3, 200.0);

/// Range of the grid half-extent over the Hertz semi-axes accepted by case runners: the
/// grid must contain the ellipse (≥ 1.0) and not waste most elements (≤ 4).
pub fn check_scale(scale: f64) -> Result<(), ContactError> {
    check_range("grid.scale", scale, 1.0, 4.0)
}
