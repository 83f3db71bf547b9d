//! FASTSIM: Kalker's simplified theory of rolling contact on an elliptic patch.
//!
//! Owns the strip-by-strip march of tractions from the leading edge with a traction bound.
//! Must not: do IO or panic; allocates its per-element output once per call.
//!
//! Source: J.J. Kalker, "A fast algorithm for the simplified theory of rolling contact",
//! *Vehicle System Dynamics* 11 (1982) 1–13. Flexibilities (the textbook, weighted-average
//! form, Kalker 1982 eq. 12; *not* CONTACT's creepage-dependent blend `simpflex`, see
//! published-tables.md §2.3(d)):
//! `L1 = 8a/(3 C11 G)`, `L2 = 8a/(3 C22 G)`, `L3 = π a sqrt(a/b)/(4 G C23)`.
//!
//! Discretisation: `ny` strips of equal width over [−b, b]; in each strip at y the patch
//! spans |x| ≤ a(y) = a·sqrt(1 − y²/b²), cut into `nx` equal elements (Kalker 1982). The
//! traction is marched from the leading edge x = +a(y) (the wheel rolls towards +x):
//! `p(x − dx) = p(x) − w(x − dx/2)·dx/L` with rigid slip `w = (ξ/L1 − φy/L3, η/L2 + φx/L3)`
//! (flexibilities folded in), then clipped to the bound `µ·p_n(x,y)`.
//!
//! Friction: Coulomb, or Polach's exponential µ(w) in the local slip speed w = V|s|, falling
//! or rising ([`Friction`]): an element slides once its traction exceeds µ(0)·p_n, and then
//! carries µ(w)·p_n with w its own slip (`local_mu`).
//!
//! Traction bound: `Elliptic` (Hertz pressure, `p_n = 3N/(2πab)·sqrt(1−x²/a²−y²/b²)`) or
//! `Parabolic` (`p_n = 2N/(πab)·(1−x²/a²−y²/b²)`, Kalker's original choice, 4/3 higher peak).

use super::hertz::HertzContact;
use super::kalker::creep_coefficients;
use super::{
    ContactError, CreepForces, Creepage, Friction, Material, SPEED_RANGE_M_S, check_range,
};

/// Shape of the traction bound.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TractionBound {
    /// µ times the Hertz (elliptical) pressure.
    Elliptic,
    /// µ times a parabolic pressure with the same resultant (Kalker 1982).
    Parabolic,
}

/// Grid and bound options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FastsimOptions {
    /// Elements per strip in the rolling direction, [1, 2000].
    pub nx: usize,
    /// Number of strips across, [1, 2000].
    pub ny: usize,
    /// Traction bound.
    pub bound: TractionBound,
}

impl Default for FastsimOptions {
    /// 40×40 with the elliptic bound: CONTACT's `fastsim.inp` grid.
    fn default() -> Self {
        FastsimOptions {
            nx: 40,
            ny: 40,
            bound: TractionBound::Elliptic,
        }
    }
}

/// Largest nx or ny accepted.
pub const MAX_ELEMENTS_PER_SIDE: usize = 2000;

/// One FASTSIM result.
#[derive(Debug, Clone, PartialEq)]
pub struct FastsimSolution {
    /// Forces on the wheel.
    pub forces: CreepForces,
    /// Area fraction of the patch in slip.
    pub slip_fraction: f64,
    /// Flexibilities L1, L2, L3 [m/Pa].
    pub flexibility_m_per_pa: [f64; 3],
    /// Per element (strip-major: `j*nx + i`, i from the leading edge): centre x [m].
    pub x_m: Vec<f64>,
    /// Centre y [m].
    pub y_m: Vec<f64>,
    /// Element area [m²].
    pub area_m2: Vec<f64>,
    /// Normal pressure used for the bound [Pa].
    pub pressure_pa: Vec<f64>,
    /// Tangential traction on the wheel (x, y) [Pa].
    pub traction_pa: Vec<[f64; 2]>,
    /// Local slip (dimensionless, per unit rolling distance; zero in stick).
    pub slip: Vec<[f64; 2]>,
}

/// Solves FASTSIM on the Hertz ellipse `contact` (its a, b, N are used).
pub fn solve(
    contact: &HertzContact,
    material: &Material,
    creepage: &Creepage,
    friction: &Friction,
    speed_m_s: f64,
    options: &FastsimOptions,
) -> Result<FastsimSolution, ContactError> {
    material.validate()?;
    creepage.validate()?;
    friction.validate()?;
    check_range("speed_m_s", speed_m_s, SPEED_RANGE_M_S.0, SPEED_RANGE_M_S.1)?;
    for (field, v) in [("grid.nx", options.nx), ("grid.ny", options.ny)] {
        if v == 0 || v > MAX_ELEMENTS_PER_SIDE {
            return Err(ContactError::GridSize {
                field,
                value: v,
                min: 1,
                max: MAX_ELEMENTS_PER_SIDE,
            });
        }
    }
    let (a, b, n) = (contact.a_m, contact.b_m, contact.normal_force_n);
    check_range("a_m", a, 1e-7, 1.0)?;
    check_range("b_m", b, 1e-7, 1.0)?;
    check_range("normal_force_n", n, 1e-9, 1e7)?;

    let k = creep_coefficients(a / b, material.poisson)?;
    let g = material.shear_modulus_pa;
    let l1 = 8.0 * a / (3.0 * k.c11 * g);
    let l2 = 8.0 * a / (3.0 * k.c22 * g);
    let l3 = std::f64::consts::PI * a * (a / b).sqrt() / (4.0 * g * k.c23);
    let (xi, eta, phi) = (creepage.longitudinal, creepage.lateral, creepage.spin_per_m);
    let p_scale = match options.bound {
        TractionBound::Elliptic => 3.0 * n / (2.0 * std::f64::consts::PI * a * b),
        TractionBound::Parabolic => 2.0 * n / (std::f64::consts::PI * a * b),
    };
    let (nx, ny) = (options.nx, options.ny);
    let total = nx * ny;
    let mut sol = FastsimSolution {
        forces: CreepForces::default(),
        slip_fraction: 0.0,
        flexibility_m_per_pa: [l1, l2, l3],
        x_m: Vec::with_capacity(total),
        y_m: Vec::with_capacity(total),
        area_m2: Vec::with_capacity(total),
        pressure_pa: Vec::with_capacity(total),
        traction_pa: Vec::with_capacity(total),
        slip: Vec::with_capacity(total),
    };
    let dy = 2.0 * b / ny as f64;
    let (mut fx, mut fy, mut mz) = (0.0, 0.0, 0.0);
    let (mut area_total, mut area_slip) = (0.0, 0.0);
    for j in 0..ny {
        let y = -b + (j as f64 + 0.5) * dy;
        let ay = a * (1.0 - (y / b).powi(2)).max(0.0).sqrt();
        let dx = 2.0 * ay / nx as f64;
        let (mut px, mut py) = (0.0_f64, 0.0_f64);
        let mut x_prev = ay; // position where (px, py) is known
        for i in 0..nx {
            let x = ay - (i as f64 + 0.5) * dx;
            let step = x_prev - x;
            let x_mid = 0.5 * (x_prev + x);
            // Rigid slip over flexibility, evaluated mid-step (exact for linear w).
            let wx = xi / l1 - phi * y / l3;
            let wy = eta / l2 + phi * x_mid / l3;
            let tx = px - wx * step;
            let ty = py - wy * step;
            let q = 1.0 - (x / a).powi(2) - (y / b).powi(2);
            let pn = match options.bound {
                TractionBound::Elliptic => p_scale * q.max(0.0).sqrt(),
                TractionBound::Parabolic => p_scale * q.max(0.0),
            };
            let t_abs = tx.hypot(ty);
            let bound_static = friction.mu_static() * pn;
            let (mut sx, mut sy) = (0.0, 0.0);
            if t_abs > bound_static {
                let mu = if friction.is_constant() {
                    friction.mu_static()
                } else if friction.is_rising() {
                    // The slip this element reports (below) is over `step` (half an element
                    // at the leading edge); the rising law is solved on that same slip.
                    local_mu(friction, t_abs, pn, l1, step.max(1e-300), speed_m_s)
                } else {
                    // Falling laws keep the former element length (bit for bit; at a sliding
                    // leading element it differs from the reported slip's `step`).
                    local_mu(friction, t_abs, pn, l1, dx.max(1e-300), speed_m_s)
                };
                let scale = mu * pn / t_abs;
                let (nxv, nyv) = (tx * scale, ty * scale);
                // s = (L/dx)(p − t): slip opposite to the traction.
                sx = l1 * (nxv - tx) / step;
                sy = l2 * (nyv - ty) / step;
                px = nxv;
                py = nyv;
                area_slip += dx * dy;
            } else {
                px = tx;
                py = ty;
            }
            let da = dx * dy;
            fx += px * da;
            fy += py * da;
            mz += (x * py - y * px) * da;
            area_total += da;
            sol.x_m.push(x);
            sol.y_m.push(y);
            sol.area_m2.push(da);
            sol.pressure_pa.push(pn);
            sol.traction_pa.push([px, py]);
            sol.slip.push([sx, sy]);
            x_prev = x;
        }
    }
    sol.forces = CreepForces {
        fx_n: fx,
        fy_n: fy,
        mz_nm: mz,
    };
    sol.slip_fraction = if area_total > 0.0 {
        area_slip / area_total
    } else {
        0.0
    };
    Ok(sol)
}

/// Local µ for a sliding element with slip-dependent friction: solves `µ = µ(V·|s|)` with
/// `|s| = L1 (|t| − µ p_n)/dx` by bisection on µ ∈ [µ_min, µ_max] (60 halvings).
///
/// The bracket holds for either sign of µ′: with `F(µ) = µ(V|s(µ)|) − µ`, F(µ_min) ≥ 0 and
/// F(µ_max) ≤ 0 because the law stays within [µ_min, µ_max]. A falling law has µ_max = µ0
/// (the former bracket [Aµ0, µ0], bit for bit); a rising law µ_min = µ0 and µ_max = Aµ0, and
/// its F is strictly decreasing (|s| falls as µ rises, the law rises with |s|), so the root is
/// unique: the element slides with µ0 p_n < |p| < Aµ0 p_n at the slip that law gives.
fn local_mu(friction: &Friction, t_abs: f64, pn: f64, l1: f64, dx: f64, speed: f64) -> f64 {
    let (mut lo, mut hi) = (friction.mu_min(), friction.mu_max());
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        let slip = (l1 * (t_abs - mid * pn) / dx).max(0.0);
        if friction.mu_at(speed * slip) > mid {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Result of the strip variant on a grid: per-element traction and slip on the grid.
#[derive(Debug, Clone, PartialEq)]
pub struct GridFastsimSolution {
    /// Forces on the wheel (moment about the grid origin).
    pub forces: CreepForces,
    /// Fraction of the contact area in slip.
    pub slip_fraction: f64,
    /// Flexibilities L1, L2, L3 used [m/Pa].
    pub flexibility_m_per_pa: [f64; 3],
    /// Traction on the wheel per element [Pa].
    pub traction_pa: Vec<[f64; 2]>,
    /// Slip velocity per element [m/s] (zero in stick).
    pub slip_velocity_m_s: Vec<[f64; 2]>,
}

/// FASTSIM strip variant for non-elliptic patches (after Kalker 1982 §5 and the strip
/// approach of Kik & Piotrowski 1996): the pressure comes from the grid (e.g. the
/// non-Hertzian normal solver), each grid row is a strip marched from its own leading edge
/// (the last element with p > 0 towards +x), the traction bound is `µ·p` element by element,
/// and the flexibilities are the textbook ones of the equivalent ellipse: `a` = half of the
/// longest strip, `b` = half the patch width, so that an elliptic patch reproduces
/// [`solve`] up to discretisation. Elements are marched in whole grid steps `dx`.
pub fn solve_on_grid(
    grid: &super::grid::Grid,
    pressure_pa: &[f64],
    material: &Material,
    creepage: &Creepage,
    friction: &Friction,
    speed_m_s: f64,
) -> Result<GridFastsimSolution, ContactError> {
    material.validate()?;
    creepage.validate()?;
    friction.validate()?;
    check_range("speed_m_s", speed_m_s, SPEED_RANGE_M_S.0, SPEED_RANGE_M_S.1)?;
    let (nx, ny) = (grid.nx, grid.ny);
    if pressure_pa.len() != grid.len() {
        return Err(ContactError::LengthMismatch {
            field: "pressure_pa",
            len: pressure_pa.len(),
            expected: grid.len(),
        });
    }
    if pressure_pa.iter().any(|p| !p.is_finite() || *p < 0.0) {
        return Err(ContactError::OutOfRange {
            field: "pressure_pa",
            value: pressure_pa
                .iter()
                .cloned()
                .find(|p| !p.is_finite() || *p < 0.0)
                .unwrap_or(f64::NAN),
            min: 0.0,
            max: f64::MAX,
        });
    }
    // Equivalent ellipse of the patch.
    let (mut longest, mut rows) = (0usize, 0usize);
    for j in 0..ny {
        let row = &pressure_pa[j * nx..(j + 1) * nx];
        let first = row.iter().position(|p| *p > 0.0);
        let last = row.iter().rposition(|p| *p > 0.0);
        if let (Some(f), Some(l)) = (first, last) {
            longest = longest.max(l - f + 1);
            rows += 1;
        }
    }
    if rows == 0 {
        return Err(ContactError::NoContact {
            reason: "the pressure is zero on the whole grid",
        });
    }
    let a = 0.5 * longest as f64 * grid.dx_m;
    let b = 0.5 * rows as f64 * grid.dy_m;
    let k = creep_coefficients(a / b, material.poisson)?;
    let g = material.shear_modulus_pa;
    let l1 = 8.0 * a / (3.0 * k.c11 * g);
    let l2 = 8.0 * a / (3.0 * k.c22 * g);
    let l3 = std::f64::consts::PI * a * (a / b).sqrt() / (4.0 * g * k.c23);
    let (xi, eta, phi) = (creepage.longitudinal, creepage.lateral, creepage.spin_per_m);
    let n = grid.len();
    let mut traction = vec![[0.0; 2]; n];
    let mut slip_v = vec![[0.0; 2]; n];
    let (mut fx, mut fy, mut mz) = (0.0, 0.0, 0.0);
    let (mut a_con, mut a_slip) = (0.0, 0.0);
    let area = grid.element_area_m2();
    let dx = grid.dx_m;
    for j in 0..ny {
        let y = grid.y(j);
        let (mut px, mut py) = (0.0_f64, 0.0_f64);
        // March from +x (leading edge) to −x; outside contact the traction resets to zero.
        for i in (0..nx).rev() {
            let kk = j * nx + i;
            let pn = pressure_pa[kk];
            if pn <= 0.0 {
                px = 0.0;
                py = 0.0;
                continue;
            }
            let x = grid.x(i);
            let tx = px - (xi / l1 - phi * y / l3) * dx;
            let ty = py - (eta / l2 + phi * x / l3) * dx;
            let t_abs = tx.hypot(ty);
            let bound_static = friction.mu_static() * pn;
            a_con += area;
            if t_abs > bound_static {
                let mu = if friction.is_constant() {
                    friction.mu_static()
                } else {
                    local_mu(friction, t_abs, pn, l1, dx, speed_m_s)
                };
                let scale = mu * pn / t_abs;
                let (nxv, nyv) = (tx * scale, ty * scale);
                slip_v[kk] = [
                    l1 * (nxv - tx) / dx * speed_m_s,
                    l2 * (nyv - ty) / dx * speed_m_s,
                ];
                px = nxv;
                py = nyv;
                a_slip += area;
            } else {
                px = tx;
                py = ty;
            }
            traction[kk] = [px, py];
            fx += px * area;
            fy += py * area;
            mz += (x * py - y * px) * area;
        }
    }
    Ok(GridFastsimSolution {
        forces: CreepForces {
            fx_n: fx,
            fy_n: fy,
            mz_nm: mz,
        },
        slip_fraction: if a_con > 0.0 { a_slip / a_con } else { 0.0 },
        flexibility_m_per_pa: [l1, l2, l3],
        traction_pa: traction,
        slip_velocity_m_s: slip_v,
    })
}
