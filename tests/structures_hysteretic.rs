//! Hysteretic (loss-factor) damping of rail pads and ballast (`TrackParams::pad_loss_factor`,
//! `ballast_loss_factor`): the layer's stiffness is k(1 + iη), frequency independent, in the
//! full FE track's frequency response; time stepping refuses it (not causal).
//!
//! References: (1) the same FE track with each layer's damper set per frequency to the
//! equivalent viscous c = η k / ω (identical dynamic stiffness at that frequency; the
//! method of tests/structures_track.rs `rolland_discrete_ballasted_track_mobility`);
//! (2) the analytic infinite Timoshenko beam on a Winkler foundation whose complex stiffness
//! is the pad–sleeper–ballast chain with hysteretic layers (track/analytic.rs
//! `boef_receptance`, `layered_foundation` with `Damping::LossFactor`; Knothe & Grassie 1993
//! §3, Thompson 2024 §3).

use corrugation::engine::fem::band::BandedSystem;
use corrugation::engine::structure::StructureSystem;
use corrugation::engine::track::analytic::{Damping, boef_receptance, layered_foundation};
use corrugation::engine::track::{
    RailPhase, TrackDirection, TrackError, TrackFe, TrackModel, TrackParams, full_receptance,
};
use corrugation::engine::wheelset::WheelsetModel;
use faer::c64;
use std::sync::Arc;

const PAD_ETA: f64 = 0.25;
const BALLAST_ETA: f64 = 1.0;

fn log_freqs(from: f64, to: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| from * (to / from).powf(i as f64 / (n - 1) as f64))
        .collect()
}

fn mid_receptance(p: &TrackParams, f: &[f64]) -> Vec<c64> {
    let fe = TrackFe::assemble(p, TrackDirection::Vertical, RailPhase::InPhase);
    let band = BandedSystem::from_dense_hysteretic(&fe.k, &fe.m, &fe.c, Some(&fe.h));
    let pt = fe.point(0.5 * p.length_m() + 0.5 * p.sleeper_spacing_m);
    full_receptance(&band, &pt, &pt, f).expect("solve")
}

/// Hysteretic FE track = the viscous FE track with c = η k / ω at each frequency, 10 Hz –
/// 2 kHz, BV50 preset: relative difference below 1e-9 (the two assemble the same complex
/// dynamic stiffness; only rounding differs).
#[test]
fn loss_factor_equals_the_equivalent_viscous_damper_at_each_frequency() {
    let mut p = TrackParams::preset("bv50-ballasted-metro").expect("preset");
    p.pad_loss_factor = Some(PAD_ETA);
    p.ballast_loss_factor = Some(BALLAST_ETA);
    let freqs = log_freqs(10.0, 2000.0, 25);
    let hyst = mid_receptance(&p, &freqs);
    for (f, h) in freqs.iter().zip(hyst) {
        let w = std::f64::consts::TAU * f;
        let mut q = p.clone();
        q.pad_loss_factor = None;
        q.ballast_loss_factor = None;
        q.pad_vertical_ns_m = PAD_ETA * q.pad_vertical_n_m / w;
        q.ballast_vertical_ns_m = BALLAST_ETA * q.ballast_vertical_n_m / w;
        let v = mid_receptance(&q, &[*f])[0];
        let rel = (h - v).norm() / v.norm();
        assert!(
            rel < 1e-9,
            "{f:.1} Hz: hysteretic {h:?} vs viscous {v:?} ({rel:.1e})"
        );
    }
}

/// A closely supported track (0.3 m spacing, so the discrete support acts as a continuous
/// one well below its pinned-pinned frequency ≈ 4.6 kHz) with hysteretic pads and ballast,
/// against the analytic beam on the complex foundation k_f(ω) = layered_foundation(pad
/// k(1 + 0.25i), half-sleeper mass, ballast k(1 + i)) / spacing: within 0.5 dB in magnitude
/// and 3° in phase at 20–700 Hz (above, the discreteness shows: +0.57 dB at 772 Hz) (the rail's own loss factor set to 0, as the analytic
/// beam has none). Per-length values are the BV50 preset's (pad 185 MN/m², ballast
/// 77 MN/m², sleeper 400 kg/m).
#[test]
fn hysteretic_track_matches_the_beam_on_a_complex_foundation() {
    let mut p = TrackParams::preset("bv50-ballasted-metro").expect("preset");
    let per_m = 1.0 / p.sleeper_spacing_m;
    let d = 0.3;
    p.rail.loss_factor = 0.0;
    p.sleeper_spacing_m = d;
    p.n_bays = 120;
    p.sleeper_mass_kg *= per_m * d;
    p.pad_vertical_n_m *= per_m * d;
    p.ballast_vertical_n_m *= per_m * d;
    p.pad_loss_factor = Some(PAD_ETA);
    p.ballast_loss_factor = Some(BALLAST_ETA);
    p.validate().expect("valid track");
    let sec = p.rail.section(TrackDirection::Vertical);
    let freqs = log_freqs(20.0, 700.0, 40);
    let fe = mid_receptance(&p, &freqs);
    let mut worst = (0.0f64, 0.0f64);
    for (f, h) in freqs.iter().zip(fe) {
        let kf = layered_foundation(
            (p.pad_vertical_n_m, Damping::LossFactor(PAD_ETA)),
            0.5 * p.sleeper_mass_kg,
            (p.ballast_vertical_n_m, Damping::LossFactor(BALLAST_ETA)),
            0.0,
            (p.subgrade_n_m, Damping::LossFactor(BALLAST_ETA)),
            d,
            *f,
        );
        let a = boef_receptance(&sec, kf, *f);
        let db = 20.0 * (h.norm() / a.norm()).log10();
        let deg = (h / a).arg().to_degrees();
        worst = (worst.0.max(db.abs()), worst.1.max(deg.abs()));
        assert!(
            db.abs() < 0.5 && deg.abs() < 3.0,
            "{f:.0} Hz: FE {:.4e} m/N vs analytic {:.4e} m/N ({db:+.2} dB, {deg:+.2}°; tol 0.5 dB, 3°)",
            h.norm(),
            a.norm()
        );
    }
    eprintln!(
        "hysteretic track vs BOEF: worst {:.3} dB, {:.2}° (20–700 Hz)",
        worst.0, worst.1
    );
}

/// Time stepping (the reduced modal model and `StructureSystem`) refuses a track with a
/// loss factor, naming the field; the full FE receptance works; a loss factor outside 0–2
/// is a range error naming the field.
#[test]
fn time_stepping_refuses_loss_factors_with_a_clear_error() {
    let mut p = TrackParams::preset("bv50-ballasted-metro").expect("preset");
    p.n_bays = 10;
    p.modal_cutoff_hz = 1000.0;
    p.ballast_loss_factor = Some(BALLAST_ETA);
    let t = Arc::new(TrackModel::new(p.clone()).expect("builds"));
    let pt = t.rail_point(0, t.middle_midspan_x_m()).unwrap();
    let full = t
        .receptance_full(TrackDirection::Vertical, &pt, &pt, &[100.0])
        .expect("frequency domain works");
    assert!(full[0].norm() > 0.0);
    let e = t
        .receptance(TrackDirection::Vertical, &pt, &pt, 100.0)
        .unwrap_err();
    assert_eq!(
        e,
        TrackError::NotCausal {
            field: "ballast_loss_factor",
            value: BALLAST_ETA
        }
    );
    let ws = Arc::new(WheelsetModel::c20_like().unwrap());
    let msg = match StructureSystem::new(t, &[ws], 1e-5) {
        Ok(_) => panic!("time stepping accepted a hysteretic track"),
        Err(e) => e.to_string(),
    };
    assert!(
        msg.contains("ballast_loss_factor") && msg.contains("not causal"),
        "{msg}"
    );
    p.pad_loss_factor = Some(3.0);
    let msg = p.validate().unwrap_err().to_string();
    assert!(msg.contains("pad_loss_factor"), "{msg}");
}
