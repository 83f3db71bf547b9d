//! The track both passages see: the finite-element track parameters of the scenario
//! ([`track_params`], with its optional ballast layer, [`apply_ballast_layer`]) and the
//! smeared-support beam receptances of the linear passage.

use rustfft::num_complex::Complex64;

use crate::engine::scenario::{Scenario, TrackSpec};
use crate::engine::track::{RailSection, TrackError, TrackParams};

/// Receptance of an infinite Euler-Bernoulli beam on a continuous two-layer support (pad,
/// sleeper mass, and `ballast` = the dynamic stiffness under the sleeper, [`below_sleeper`],
/// smeared over the sleeper spacing), point force at x = 0:
/// α = 1/(EI · 2√2 · b^(3/4)), b = (s(ω) - m ω²)/EI — the inverse Fourier integral of
/// 1/(EI k⁴ + s - m ω²), principal branch (Im b > 0 with damping, e^{iωt} convention). The
/// static limit is 1/(8 EI β³), the formula used in presets.md §4.
pub(super) fn beam_receptance(
    omega: f64,
    ei: f64,
    mass_per_m: f64,
    pad: Complex64,
    sleeper_mass: f64,
    ballast: Complex64,
    spacing: f64,
) -> Complex64 {
    let s = crate::engine::track::roll::smeared_support(omega, pad, sleeper_mass, ballast, spacing);
    beam_receptance_on(omega, ei, mass_per_m, s)
}

/// [`beam_receptance`] on a given smeared support `support` [N/m per m] (the flexible
/// sleeper's symmetric or antisymmetric seat impedance behind the pad,
/// `track::sleeper::smeared_support_on_seat`).
pub(super) fn beam_receptance_on(
    omega: f64,
    ei: f64,
    mass_per_m: f64,
    support: Complex64,
) -> Complex64 {
    let b = (support - mass_per_m * omega * omega) / ei;
    1.0 / (ei * 2.0 * std::f64::consts::SQRT_2 * b.powf(0.75))
}

/// The scenario's optional vibrating ballast layer on the FE track parameters:
/// `track.ballast_mass_kg` (absent or 0 keeps the ballast spring to ground) and the subgrade
/// under it (absent: the preset's 80 MN/m / 30 kN·s/m, `track::TrackParams::preset`).
/// Applied once, in [`track_params`], the track parameters both passages use.
pub fn apply_ballast_layer(tp: &mut TrackParams, t: &TrackSpec) {
    if let Some(m) = t.ballast_mass_kg {
        tp.ballast_mass_kg = m;
    }
    if let Some(k) = t.subgrade_stiffness_n_m {
        tp.subgrade_n_m = k;
    }
    if let Some(c) = t.subgrade_damping_n_s_m {
        tp.subgrade_ns_m = c;
    }
}

/// Dynamic stiffness under the sleeper per rail seat [N/m] at ω [rad/s]: the ballast
/// spring–damper `ballast` to ground when `ballast_mass_kg` is 0, else the ballast in series
/// with the vibrating ballast mass on the subgrade (the three-layer support of Zhai, Wang &
/// Lin 2004, J. Sound Vib. 270, 673–683): k_b (k_g − m_b ω²) / (k_b + k_g − m_b ω²).
pub(super) fn below_sleeper(
    omega: f64,
    ballast: Complex64,
    ballast_mass_kg: f64,
    subgrade: Complex64,
) -> Complex64 {
    if ballast_mass_kg > 0.0 {
        let lower = subgrade - ballast_mass_kg * omega * omega;
        ballast * lower / (ballast + lower)
    } else {
        ballast
    }
}

/// The track of the scenario as a finite-element model: the preset of the scenario's rail
/// (`bv50-ballasted-metro` or `60e1-ballasted`, track/mod.rs) with the scenario's rail,
/// pad, sleeper and ballast values (pad stiffnesses scaled by the effect `rail_pad_stiffness`;
/// the scenario's single pad damping applies vertically and laterally, as in the linear
/// model). Lateral ballast values stay those of the preset (the scenario has none).
pub fn track_params(scenario: &Scenario) -> Result<TrackParams, TrackError> {
    let s = scenario.spec();
    let t = &s.track;
    let preset = match t.rail.as_str() {
        "60e1" => "60e1-ballasted",
        _ => "bv50-ballasted-metro",
    };
    let mut p = TrackParams::preset(preset)?;
    let pad_scale = scenario
        .effect("rail_pad_stiffness")
        .map(|e| e.get("scale"))
        .unwrap_or(1.0);
    let base: RailSection = p.rail;
    p.rail = RailSection {
        mass_kg_m: t.rail_mass_kg_m,
        i_vertical_m4: t.rail_iy_m4,
        i_lateral_m4: t.rail_iz_m4,
        youngs_pa: t.rail_youngs_modulus_pa,
        ..base
    };
    p.sleeper_spacing_m = t.sleeper_spacing_m;
    p.n_bays = t.bays as usize;
    p.sleeper_mass_kg = 2.0 * t.half_sleeper_mass_kg;
    p.sleeper_roll_inertia_kg_m2 = p.sleeper_mass_kg * 2.5 * 2.5 / 12.0;
    p.pad_vertical_n_m = pad_scale * t.pad_stiffness_n_m;
    p.pad_lateral_n_m = pad_scale * t.pad_lateral_stiffness_n_m;
    p.pad_vertical_ns_m = t.pad_damping_n_s_m;
    p.pad_lateral_ns_m = t.pad_damping_n_s_m;
    p.ballast_vertical_n_m = t.ballast_stiffness_n_m;
    p.ballast_vertical_ns_m = t.ballast_damping_n_s_m;
    // The optional vibrating ballast mass and subgrade (Zhai's three-layer support), so the
    // time-domain and frequency-domain passages see the same track.
    apply_ballast_layer(&mut p, t);
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Static limit of the beam receptance: 1/(8 EI β³), β⁴ = k/(4EI) (Winkler beam, Hetényi
    /// 1946), pad and ballast in series. ±1e-9 relative. presets.md §4 quotes a point
    /// stiffness of 80 MN/m for this set [C]; ±10 %.
    #[test]
    fn beam_receptance_static_limit() {
        let ei = 2.1e11 * 1.93e-5;
        let (kp, kb, d): (f64, f64, f64) = (1.2e8, 5.0e7, 0.65);
        let k = (kp * kb / (kp + kb)) / d;
        let beta = (k / (4.0 * ei)).powf(0.25);
        let want = 1.0 / (8.0 * ei * beta.powi(3));
        let got = beam_receptance(
            1e-9,
            ei,
            50.0,
            Complex64::new(kp, 0.0),
            130.0,
            Complex64::new(kb, 0.0),
            d,
        );
        assert!((got.re - want).abs() < 1e-9 * want, "{got} vs {want}");
        let point = 1.0 / want;
        assert!((point / 80e6 - 1.0).abs() < 0.1, "point stiffness {point}");
    }

    /// The beam receptance with the `bv50-ballasted-metro` values (presets.md §7: BV50 EI,
    /// 50 kg/m, pad 120 MN/m / 30 kN·s/m, half sleeper 130 kg, ballast 50 MN/m / 50 kN·s/m,
    /// 0.65 m) at ω.
    fn preset_beam(w: f64) -> Complex64 {
        beam_receptance(
            w,
            2.1e11 * 1.93e-5,
            50.0,
            Complex64::new(1.2e8, w * 3e4),
            130.0,
            Complex64::new(5e7, w * 5e4),
            0.65,
        )
    }

    /// The smeared two-layer beam against the track pillar's FE model (discrete pads and
    /// sleepers, Timoshenko rail, `track::TrackModel`, bv50-ballasted-metro preset: the same
    /// vertical pad, sleeper and ballast values as the stockholm preset): the vertical rail
    /// receptance at 50-300 Hz, mean of mid-span and above-sleeper, within 20 % in magnitude
    /// and 0.3 rad in phase. This is the link that sets the phase of the dynamic normal
    /// force (arg P/r ≈ +1.1 rad at 180 Hz, the ballast-damped track).
    #[test]
    fn beam_receptance_matches_the_fe_track_vertically() {
        use crate::engine::track::{TrackDirection, TrackModel};
        let t = TrackModel::from_preset("bv50-ballasted-metro").expect("track");
        let pm = t.rail_point(0, t.middle_midspan_x_m()).expect("point");
        let ps = t.rail_point(0, t.middle_sleeper_x_m()).expect("point");
        for f in [50.0, 110.0, 180.0, 300.0] {
            let w = std::f64::consts::TAU * f;
            let beam = preset_beam(w);
            let fe = 0.5
                * (t.receptance(TrackDirection::Vertical, &pm, &pm, f)
                    .expect("r")
                    + t.receptance(TrackDirection::Vertical, &ps, &ps, f)
                        .expect("r"));
            let ratio = beam / fe;
            assert!(
                (ratio.norm() - 1.0).abs() < 0.2 && ratio.arg().abs() < 0.3,
                "{f} Hz: beam {beam} vs FE {fe} (tolerance 20 %, 0.3 rad)"
            );
        }
    }

    /// Above the support resonance the receptance is mass-like with losses: Re < 0, Im < 0
    /// (e^{iωt} convention).
    #[test]
    fn beam_receptance_high_frequency_sign() {
        let w = std::f64::consts::TAU * 1500.0;
        let a = preset_beam(w);
        assert!(a.re < 0.0 && a.im < 0.0, "{a}");
    }
}
