//! Kalker's linear theory of rolling contact for elliptic contact areas: the creepage
//! coefficients C11, C22, C23 (and C33) as functions of a/b and ν.
//!
//! Owns the table and its interpolation. Must not: do IO or panic.
//!
//! Source: Kalker 1990, *Three-dimensional elastic bodies in rolling contact*, Table E.3, as
//! coded in CONTACT (`eve70a/CONTACT`, `src/m_hertz.f90`, subroutine `linrol`) and copied in
//! published-tables.md §2.1: linear in g = min(a/b, b/a) between rows; in ν a Lagrange
//! parabola through ν = 0, ¼, ½ fitted to 1/C; closed-form asymptotes below the table (CONTACT switches at g < 0.101; we switch at g < 0.1 so that the g = 0.1 row is returned exactly as tabulated).
//!
//! C33 is not in CONTACT's table. The C33 columns below are Kalker's Table E.3 values as
//! reproduced in the rail-vehicle literature (e.g. Iwnicki (ed.), *Handbook of Railway
//! Vehicle Dynamics*, 2006, Table 4.2) — marked [U] in published-tables.md: not verified
//! against a retrieved copy of the original. C23 and C33 are dimensionless:
//! `Fy = −G c² (C22 η + c C23 φ)`, `Mz = G c³ C23 η − G c⁴ C33 φ`, `c = sqrt(ab)`.

use super::{ContactError, check_range};

/// The four coefficients at one (a/b, ν).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KalkerCoefficients {
    pub c11: f64,
    pub c22: f64,
    pub c23: f64,
    pub c33: f64,
}

/// Rows g = 0.1 … 1.0; columns ν = 0, 0.25, 0.5. Table E.3, case a ≤ b (g = a/b).
const G_NODES: [f64; 10] = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0];

#[rustfmt::skip]
const C11_A_LE_B: [[f64; 3]; 10] = [
    [2.51, 3.31, 4.85], [2.59, 3.37, 4.81], [2.68, 3.44, 4.80], [2.78, 3.53, 4.82],
    [2.88, 3.62, 4.83], [2.98, 3.72, 4.91], [3.09, 3.81, 4.97], [3.19, 3.91, 5.05],
    [3.29, 4.01, 5.12], [3.40, 4.12, 5.20],
];
/// Table values, not π (3.14 is Kalker's printed C22).
#[rustfmt::skip]
#[allow(clippy::approx_constant)]
const C22_A_LE_B: [[f64; 3]; 10] = [
    [2.51, 2.52, 2.53], [2.59, 2.63, 2.66], [2.68, 2.75, 2.81], [2.78, 2.88, 2.98],
    [2.88, 3.01, 3.14], [2.98, 3.14, 3.31], [3.09, 3.28, 3.48], [3.19, 3.41, 3.65],
    [3.29, 3.54, 3.82], [3.40, 3.67, 3.98],
];
#[rustfmt::skip]
const C23_A_LE_B: [[f64; 3]; 10] = [
    [0.334, 0.473, 0.731], [0.483, 0.603, 0.809], [0.607, 0.715, 0.889], [0.720, 0.823, 0.977],
    [0.827, 0.929, 1.07], [0.930, 1.03, 1.18], [1.03, 1.14, 1.29], [1.13, 1.25, 1.40],
    [1.23, 1.36, 1.51], [1.33, 1.47, 1.63],
];
/// [U] see module doc.
#[rustfmt::skip]
const C33_A_LE_B: [[f64; 3]; 10] = [
    [6.42, 7.78, 11.7], [3.46, 4.06, 5.66], [2.49, 2.80, 3.72], [2.02, 2.23, 2.77],
    [1.74, 1.88, 2.28], [1.56, 1.66, 1.94], [1.43, 1.50, 1.73], [1.34, 1.39, 1.57],
    [1.27, 1.30, 1.45], [1.21, 1.24, 1.37],
];
/// Table E.3, case a > b (g = b/a), rows g = 0.1 … 1.0.
#[rustfmt::skip]
const C11_A_GT_B: [[f64; 3]; 10] = [
    [10.7, 11.7, 12.9], [6.96, 7.78, 8.82], [5.57, 6.34, 7.34], [4.84, 5.57, 6.57],
    [4.37, 5.10, 6.11], [4.06, 4.78, 5.80], [3.82, 4.54, 5.58], [3.65, 4.36, 5.42],
    [3.51, 4.22, 5.30], [3.40, 4.12, 5.20],
];
#[rustfmt::skip]
const C22_A_GT_B: [[f64; 3]; 10] = [
    [10.7, 12.8, 16.0], [6.96, 8.14, 9.79], [5.57, 6.40, 7.51], [4.84, 5.48, 6.31],
    [4.37, 4.90, 5.56], [4.06, 4.50, 5.04], [3.82, 4.21, 4.67], [3.65, 3.99, 4.39],
    [3.51, 3.81, 4.16], [3.40, 3.67, 3.98],
];
#[rustfmt::skip]
const C23_A_GT_B: [[f64; 3]; 10] = [
    [12.2, 14.6, 18.0], [5.72, 6.63, 7.89], [3.79, 4.32, 5.01], [2.88, 3.24, 3.70],
    [2.35, 2.62, 2.96], [2.01, 2.23, 2.50], [1.76, 1.95, 2.18], [1.58, 1.75, 1.94],
    [1.44, 1.59, 1.77], [1.33, 1.47, 1.63],
];
/// [U] see module doc.
#[rustfmt::skip]
const C33_A_GT_B: [[f64; 3]; 10] = [
    [0.732, 0.725, 0.615], [0.801, 0.794, 0.719], [0.859, 0.852, 0.814], [0.912, 0.910, 0.890],
    [0.958, 0.960, 0.965], [1.01, 1.02, 1.04], [1.06, 1.07, 1.11], [1.11, 1.12, 1.19],
    [1.16, 1.18, 1.28], [1.21, 1.24, 1.37],
];

/// Kalker's coefficients at `a_over_b` (a along rolling) and Poisson's ratio `poisson`.
///
/// Errors: `a_over_b` outside [1e-3, 1e3], `poisson` outside [0, 0.5], NaN.
pub fn creep_coefficients(a_over_b: f64, poisson: f64) -> Result<KalkerCoefficients, ContactError> {
    check_range("a_over_b", a_over_b, 1e-3, 1e3)?;
    check_range("poisson", poisson, 0.0, 0.5)?;
    let nu = poisson;
    let a_le_b = a_over_b <= 1.0;
    let g = if a_le_b { a_over_b } else { 1.0 / a_over_b };
    if g < 0.1 {
        return Ok(asymptotes(g, nu, a_le_b));
    }
    let (t11, t22, t23, t33) = if a_le_b {
        (&C11_A_LE_B, &C22_A_LE_B, &C23_A_LE_B, &C33_A_LE_B)
    } else {
        (&C11_A_GT_B, &C22_A_GT_B, &C23_A_GT_B, &C33_A_GT_B)
    };
    Ok(KalkerCoefficients {
        c11: interpolate(t11, g, nu),
        c22: interpolate(t22, g, nu),
        c23: interpolate(t23, g, nu),
        c33: interpolate(t33, g, nu),
    })
}

/// Linear in g between table rows, then CONTACT's parabola in ν through 1/C.
fn interpolate(table: &[[f64; 3]; 10], g: f64, nu: f64) -> f64 {
    let g = g.clamp(0.1, 1.0);
    let pos = (g - 0.1) / 0.1;
    let i = (pos.floor() as usize).min(8);
    let t = (g - G_NODES[i]) / (G_NODES[i + 1] - G_NODES[i]);
    let col = |j: usize| table[i][j] + t * (table[i + 1][j] - table[i][j]);
    let (c0, c1, c2) = (col(0), col(1), col(2));
    let inv = 8.0 * (nu - 0.25) * (nu - 0.5) / c0 - 16.0 * nu * (nu - 0.5) / c1
        + 8.0 * nu * (nu - 0.25) / c2;
    1.0 / inv
}

/// Slender-ellipse asymptotes (Kalker 1990, as coded in CONTACT `linrol`; published-tables.md
/// §2.1). C33 has no asymptote in that source: it is taken from the g = 0.1 table row [U].
fn asymptotes(g: f64, nu: f64, a_le_b: bool) -> KalkerCoefficients {
    use std::f64::consts::PI;
    let c33_row = if a_le_b { &C33_A_LE_B } else { &C33_A_GT_B };
    let c33 = interpolate(c33_row, 0.1, nu);
    if a_le_b {
        KalkerCoefficients {
            c11: PI * PI / (4.0 * (1.0 - nu)),
            c22: PI * PI / 4.0,
            c23: PI * g.sqrt() / (3.0 * (1.0 - nu)) * (1.0 + nu * ((16.0 / g).ln() - 5.0)),
            c33,
        }
    } else {
        let alpha = (16.0 / (g * g)).ln();
        let ln4 = 4.0_f64.ln();
        let d22 = (1.0 - nu) * alpha + 2.0 * nu;
        KalkerCoefficients {
            c11: 2.0 * PI / ((alpha - 2.0 * nu) * g) * (1.0 + (3.0 - ln4) / (alpha - 2.0 * nu)),
            c22: 2.0 * PI / g * (1.0 + (1.0 - nu) * (3.0 - ln4) / d22) / d22,
            c23: 2.0 * PI / (3.0 * g.powf(1.5) * ((1.0 - nu) * alpha - 2.0 + 4.0 * nu)),
            c33,
        }
    }
}

/// Kalker's linear-theory forces (valid for vanishing creepage; CONTACT's sign convention):
/// `Fx = −G ab C11 ξ`, `Fy = −G ab (C22 η + sqrt(ab) C23 φ)`,
/// `Mz = G (ab)^1.5 C23 η − G (ab)² C33 φ`.
pub fn linear_forces(
    a_m: f64,
    b_m: f64,
    material: &super::Material,
    creepage: &super::Creepage,
) -> Result<super::CreepForces, ContactError> {
    let k = creep_coefficients(a_m / b_m, material.poisson)?;
    let g = material.shear_modulus_pa;
    let c2 = a_m * b_m;
    let c = c2.sqrt();
    Ok(super::CreepForces {
        fx_n: -g * c2 * k.c11 * creepage.longitudinal,
        fy_n: -g * c2 * (k.c22 * creepage.lateral + c * k.c23 * creepage.spin_per_m),
        mz_nm: g * c2 * c * k.c23 * creepage.lateral - g * c2 * c2 * k.c33 * creepage.spin_per_m,
    })
}
