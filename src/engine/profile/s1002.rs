//! The S1002 wheel profile (EN 13715) as its published piecewise definition.
//!
//! Owns the closed-form height F(S) and its first two derivatives; must not hold any
//! wheelset placement (that is [`super::WheelProfile`]'s and the geometry module's job).
//!
//! Source: the piecewise definition "courtesy of Dr. H. Netter, DLR Oberpfaffenhofen", as
//! tabulated in reference/published-tables.md §2.6 (sections A–H and coefficients).
//! S in mm from the taping line (flange back at S = −70), F(S) in mm, positive toward the
//! flange tip (i.e. a larger rolling radius).

/// Coefficients of section A (published-tables.md §2.6).
const AA: f64 = 1.364323640;
const BA: f64 = 0.066666667;
/// Section B polynomial coefficients (published-tables.md §2.6).
const BB: f64 = 3.358537058e-2;
const CB: f64 = 1.565681624e-3;
const DB: f64 = 2.810427944e-5;
const EB: f64 = 5.844240864e-8;
const FB: f64 = 1.562379023e-8;
const GB: f64 = 5.309217349e-15;
const HB: f64 = 5.957839843e-12;
const IB: f64 = 2.646656573e-13;
/// Section C polynomial coefficients.
const AC: f64 = 4.320221063e3;
const BC: f64 = 1.038384026e3;
const CC: f64 = 1.065501873e2;
const DC: f64 = 6.051367875;
const EC: f64 = 2.054332446e-1;
const FC: f64 = 4.169739389e-3;
const GC: f64 = 4.687195829e-5;
const HC: f64 = 2.252755540e-7;
/// Sections D–H (circular arcs and one straight line).
const AD: f64 = 16.446;
const BD: f64 = 13.0;
const CD: f64 = 26.210665;
const AE: f64 = 93.576667419;
const BE: f64 = 2.747477419;
const AF: f64 = 8.834924130;
const BF: f64 = 20.0;
const CF: f64 = 58.558326413;
const AG: f64 = 16.0;
const BG: f64 = 12.0;
const CG: f64 = 55.0;
const AH: f64 = 9.519259302;
const BH: f64 = 20.5;
const CH: f64 = 49.5;

/// Section boundaries in mm (published-tables.md §2.6).
pub const S_FIELD_END_MM: f64 = 60.0;
const S_AB: f64 = 32.15796;
const S_BC: f64 = -26.0;
const S_CD: f64 = -35.0;
const S_DE: f64 = -38.426669071;
const S_EF: f64 = -39.764473993;
const S_FG: f64 = -49.662510381;
const S_GH: f64 = -62.764705882;
/// Flange back (vertical tangent there, so evaluation stops just short of it).
pub const S_FLANGE_BACK_MM: f64 = -70.0;

/// Height F (mm), slope dF/dS and second derivative d²F/dS² (1/mm) at `s_mm`.
///
/// `s_mm` is clamped into [−70, 60]; callers keep to the domain of the wheel profile.
pub fn eval_mm(s_mm: f64) -> (f64, f64, f64) {
    let s = s_mm.clamp(S_FLANGE_BACK_MM, S_FIELD_END_MM);
    if s >= S_AB {
        (AA - BA * s, -BA, 0.0)
    } else if s >= S_BC {
        // F = −BB·S + CB·S² − DB·S³ + EB·S⁴ − FB·S⁵ + GB·S⁶ − HB·S⁷ + IB·S⁸
        let c = [0.0, -BB, CB, -DB, EB, -FB, GB, -HB, IB];
        poly(&c, s)
    } else if s >= S_CD {
        // F = −AC − BC·S − CC·S² − DC·S³ − EC·S⁴ − FC·S⁵ − GC·S⁶ − HC·S⁷
        let c = [-AC, -BC, -CC, -DC, -EC, -FC, -GC, -HC];
        poly(&c, s)
    } else if s >= S_DE {
        arc(AD, BD, CD, -1.0, s)
    } else if s >= S_EF {
        (-AE - BE * s, -BE, 0.0)
    } else if s >= S_FG {
        arc(AF, BF, CF, 1.0, s)
    } else if s >= S_GH {
        arc(AG, BG, CG, 1.0, s)
    } else {
        arc(AH, BH, CH, 1.0, s)
    }
}

/// Value, first and second derivative of Σ c_k s^k (Horner).
fn poly(c: &[f64], s: f64) -> (f64, f64, f64) {
    let (mut f, mut d1, mut d2) = (0.0, 0.0, 0.0);
    for &ck in c.iter().rev() {
        d2 = d2 * s + 2.0 * d1;
        d1 = d1 * s + f;
        f = f * s + ck;
    }
    (f, d1, d2)
}

/// F = a + sign·√(r² − (s + c)²) with its derivatives.
fn arc(a: f64, r: f64, c: f64, sign: f64, s: f64) -> (f64, f64, f64) {
    let u = s + c;
    let w = (r * r - u * u).max(0.0);
    // Guard the vertical tangent at the flange back (u = ±r) so slopes stay finite.
    let wg = w.max(1e-12);
    (
        a + sign * w.sqrt(),
        -sign * u / wg.sqrt(),
        -sign * r * r / (wg * wg.sqrt()),
    )
}
