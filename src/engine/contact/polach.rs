//! Polach's closed-form saturating creep law, for fast online use in the time-domain passage.
//!
//! Owns: `Fx, Fy` (with spin) of an elliptic contact from creepages, friction (constant or
//! falling with slip speed) and rolling speed. Must not: iterate, do IO, or panic.
//!
//! Source: O. Polach, "A fast wheel–rail forces calculation computer code", *Vehicle System
//! Dynamics* Suppl. 33 (1999) 728–739, eqs. (8)–(17); falling friction and reduction factors
//! kA, kS: Polach, *Wear* 258 (2005) 992–1000, eqs. (19)–(23). The contact shear stiffness is
//! taken from Kalker's coefficients, `C = 3 G c_jj / (8a)`, so that the law reproduces Kalker's
//! linear theory at vanishing creepage (tested).
//!
//! Polach gives no spin moment: `mz_nm` is Kalker's linear `Mz` with its η term scaled by the
//! saturation ratio of the translational force and its φ term by that of the spin force (an
//! engineering approximation; use FASTSIM or the exact solver when Mz matters).
//!
//! Spin correction (Polach 1999 eq. 14): `η_C = η + φa` if `|η + φa| > |η|`, else `η`. Only
//! `|η_C|` enters (through `s_C = sqrt(ξ² + η_C²)`), so the original is continuous but has a
//! kink at `η = −φa/2` (for ξ = 0 the slope ∂Fy/∂η jumps by a factor ≈ 2.5 on the fastsim
//! geometry), which stalls Newton iterations of the curving solver. Here the switch is
//! smoothed: `η_C² = η² + m(z)`, `z = (η + φa)² − η² = φa(2η + φa)`,
//! `m(z) = (z + sqrt(z² + ε²))/2` (a smooth max(z, 0)) with `ε = (φa)²/2`. Away from the
//! switch (`|z| ≫ ε`) this is eq. 14 to `O(ε²/|z|)`; at the switch `|η_C| = 0.61 φa` instead
//! of 0.5 φa. It is C∞ in η and φ, and reduces to `|η|` without spin.
//!
//! Accuracy with large spin is limited (tests/contact_creep_laws.rs): for CONTACT's
//! `fastsim` spin + lateral case (published-tables.md §2.3(d), η = −0.125 φa) this law gives
//! Fy/µFn = −0.635 (eq. 14 unsmoothed: −0.647) against the half-space −0.6074 and FASTSIM's
//! −0.60. Against FASTSIM (elliptic bound) on that geometry Fy agrees within 0.07 µFn for
//! η ∈ [−φa/8, φa/2] only: when η opposes the spin (η < −φa/4) Polach's spin force is far
//! too large (η = −φa: Fy/µFn = +0.22 against FASTSIM's +0.62, both forms of eq. 14), and
//! for η > φa/2 the law saturates early (η = φa: −0.85 against −0.96). Use FASTSIM or the
//! exact solver where spin dominates.

use super::hertz::HertzContact;
use super::kalker::creep_coefficients;
use super::{
    ContactError, CreepForces, Creepage, Friction, Material, SPEED_RANGE_M_S, check_range,
};

/// Polach's reduction factors (2005): kA in the area of adhesion, kS in the area of slip;
/// 1.0 and 1.0 give the theoretical (Kalker-consistent) law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolachReduction {
    /// kA, (0, 1].
    pub k_a: f64,
    /// kS, (0, 1].
    pub k_s: f64,
}

impl PolachReduction {
    /// kA = kS = 1: the theoretical law without empirical reduction.
    pub const THEORETICAL: PolachReduction = PolachReduction { k_a: 1.0, k_s: 1.0 };
}

/// Creep forces on the wheel with the theoretical law (kA = kS = 1).
pub fn creep_forces(
    contact: &HertzContact,
    material: &Material,
    creepage: &Creepage,
    friction: &Friction,
    speed_m_s: f64,
) -> Result<CreepForces, ContactError> {
    creep_forces_with(
        contact,
        material,
        creepage,
        friction,
        speed_m_s,
        &PolachReduction::THEORETICAL,
    )
}

/// Creep forces on the wheel with Polach's reduction factors.
pub fn creep_forces_with(
    contact: &HertzContact,
    material: &Material,
    creepage: &Creepage,
    friction: &Friction,
    speed_m_s: f64,
    reduction: &PolachReduction,
) -> Result<CreepForces, ContactError> {
    material.validate()?;
    creepage.validate()?;
    friction.validate()?;
    check_range("speed_m_s", speed_m_s, SPEED_RANGE_M_S.0, SPEED_RANGE_M_S.1)?;
    check_range("reduction.k_a", reduction.k_a, 1e-6, 1.0)?;
    check_range("reduction.k_s", reduction.k_s, 1e-6, 1.0)?;
    let (a, b, n) = (contact.a_m, contact.b_m, contact.normal_force_n);
    check_range("a_m", a, 1e-7, 1.0)?;
    check_range("b_m", b, 1e-7, 1.0)?;
    check_range("normal_force_n", n, 1e-9, 1e7)?;

    let k = creep_coefficients(a / b, material.poisson)?;
    let g = material.shear_modulus_pa;
    let (sx, sy, phi) = (creepage.longitudinal, creepage.lateral, creepage.spin_per_m);
    // Eq. (14): lateral creepage corrected for spin, |η_C| = max(|η|, |η + φa|), made smooth
    // (module doc): η_C² = η² + m(z), z = (η + φa)² − η² = φa(2η + φa), with the smooth
    // maximum m(z) = (z + sqrt(z² + ε²))/2 of z and 0, ε = (φa)²/2.
    let pa = phi * a;
    let z = pa * (2.0 * sy + pa);
    let eps_z = 0.5 * pa * pa;
    let sy_c2 = sy * sy + 0.5 * (z + z.hypot(eps_z));
    let s_c = (sx * sx + sy_c2).sqrt();
    if s_c == 0.0 {
        return Ok(CreepForces::default());
    }
    let mu = friction.mu_at(s_c * speed_m_s);
    // Eq. (9)-(10): gradient of tangential stress, with C = 3 G c_jj/(8a); c_jj weights
    // Kalker's C11, C22 by the direction of the translational creepage (without spin).
    let s_t = sx.hypot(sy);
    let c_jj = if s_t > 0.0 {
        ((k.c11 * sx / s_t).powi(2) + (k.c22 * sy / s_t).powi(2)).sqrt()
    } else {
        k.c22
    };
    let eps = std::f64::consts::FRAC_PI_4 * g * a * b * c_jj * s_c / (n * mu);
    let (ka, ks) = (reduction.k_a * eps, reduction.k_s * eps);
    let f = 2.0 * n * mu / std::f64::consts::PI * (ka / (1.0 + ka * ka) + ks.atan());
    let fx = -f * sx / s_c;
    let fy_trans = -f * sy / s_c;
    // Eq. (15)-(17): spin contribution to the lateral force.
    let spin_factor = 1.0 + 6.3 * (1.0 - (-a / b).exp());
    let c = (a * b).sqrt();
    let eps_m = 8.0 / 3.0 * g * b * c * k.c23 * s_c / (n * mu * spin_factor);
    let d = (eps_m * eps_m - 1.0) / (eps_m * eps_m + 1.0);
    let k_m = eps_m.abs() * (d.powi(3) / 3.0 - d * d / 2.0 + 1.0 / 6.0)
        - (1.0 - d * d).max(0.0).powf(1.5) / 3.0;
    // Mz (module doc): Kalker's linear terms, the η term scaled by the saturation of the
    // translational law, the φ term by the saturation of the spin law.
    let lin_f = g * a * b * c_jj * s_c;
    let sat_f = if lin_f > 0.0 { f / lin_f } else { 1.0 };
    let lin_spin = g * a * b * c * k.c23 * phi;
    let spin_force = 9.0 / 16.0 * a * n * mu * k_m * spin_factor * phi / s_c;
    let sat_s = if lin_spin != 0.0 {
        (-spin_force / lin_spin).clamp(0.0, 1.0)
    } else {
        1.0
    };
    let mz = g * a * b * c * k.c23 * sy * sat_f - g * (a * b).powi(2) * k.c33 * phi * sat_s;
    Ok(CreepForces {
        fx_n: fx,
        fy_n: fy_trans + spin_force,
        mz_nm: mz,
    })
}
