//! The laws both passage models share, each written once: the flange spring, Archard's
//! wear as frictional work and the `wear_regimes` transition of its coefficient.

/// Lateral stiffness of a flange contact [N/m]: the order of a Hertz contact stiffness at the
/// gauge corner (k_H = 1.5 N/δ ≈ 1e9 N/m for 50 kN) [U].
pub(crate) const FLANGE_STIFFNESS_N_M: f64 = 1.0e9;

/// Factor on Archard's k of the effect `wear_regimes` (threshold [N/mm²], severe factor) at
/// creep force `t` [N], creepage magnitude `gamma` and Hertz semi-axes `a_m`, `b_m`: a
/// logistic step of width 10 % of the threshold in the frictional power density T·γ/(πab)
/// [N/mm²], from 1 (mild) to the severe factor; 1 when the effect is off.
pub(crate) fn wear_regime_factor(
    regimes: Option<(f64, f64)>,
    t: f64,
    gamma: f64,
    a_m: f64,
    b_m: f64,
) -> f64 {
    match regimes {
        Some((threshold, factor)) => {
            let area_mm2 = std::f64::consts::PI * a_m * b_m * 1e6;
            let x = t * gamma / area_mm2;
            let s = 1.0 / (1.0 + (-(x - threshold) / (0.1 * threshold)).exp());
            1.0 + (factor - 1.0) * s
        }
        None => 1.0,
    }
}

/// Wear depth per rolled length [m]: Archard, V = k N s / H, with the slip distance per
/// rolled length taken from the frictional work T·γ / (µN) (exact in full sliding;
/// frictional-work form in partial slip), spread over the running band 2b.
pub(crate) fn archard_depth(
    k: f64,
    t: f64,
    gamma: f64,
    mu: f64,
    hardness_pa: f64,
    b_m: f64,
) -> f64 {
    k * t * gamma / (mu * hardness_pa * 2.0 * b_m)
}
