//! Why the time-domain passage (online Hertz + Polach law, small amplitude) and the linear
//! frequency-domain passage give different H(1/λ) on the same scenario. Each difference
//! between the two models is taken out of the time-domain passage by a test-only switch
//! ([`GapSwitches`], default = the model) and the transfer per DFT bin compared with
//! `LinearPassage::transfer`. Reduced size (0.8 m segment, 30-bay track, low rail, as
//! tests/growth_time_domain.rs). A unit test inside the crate, so the switches never reach
//! a production build.

use rustfft::num_complex::Complex64;
use serde_json::json;

use super::{CreepLaw, GapSwitches, NonHertzian, TimeDomainPassage};
use crate::engine::passage::LinearPassage;
use crate::engine::rail::Rail;
use crate::engine::scenario::{self, Scenario, ScenarioRequest};
use crate::engine::spectrum::{dft_bin, multisine};

/// The reduced time-domain scenario of tests/growth_time_domain.rs (0.8 m of rail holds
/// whole periods of 40, 50, 61.5 and 80 mm; 30 sleeper bays), 16 × 16 grid.
fn reduced() -> Scenario {
    reduced_with(json!({}))
}

/// [`reduced`] with `effects` overrides.
fn reduced_with(effects: serde_json::Value) -> Scenario {
    scenario::resolve(&ScenarioRequest {
        preset: Some("stockholm-r120".into()),
        overrides: Some(json!({
            "max_wear_steps": 3,
            "track": { "bays": 30 },
            "evaluate": { "rails": ["low"] },
            "numerics": { "passage_model": "time_domain", "segment_length_m": 0.8,
                          "dx_m": 5.0e-4, "time_step_s": 2.0e-5,
                          "contact_grid_nx": 16, "contact_grid_ny": 16 },
            "effects": effects,
        })),
        outputs: None,
    })
    .expect("reduced scenario resolves")
}

/// DFT bins of the 0.8 m record: 80, 61.5, 50, 40 mm.
const BINS: [usize; 4] = [10, 13, 16, 20];

/// H per bin of one time-domain passage (online Polach law, wear from it) over a 1 µm
/// multi-sine, with the given switches.
fn td_h(s: &Scenario, gap: GapSwitches) -> Vec<Complex64> {
    let mut p = TimeDomainPassage::with_options(s, CreepLaw::Polach, NonHertzian::Off)
        .expect("passage plans");
    p.set_gap_switches(gap);
    let n = (s.spec().numerics.segment_length_m / s.spec().numerics.dx_m).round() as usize;
    let z = multisine(n, &BINS, 1e-6);
    let out = p.run(&[(Rail::Low, &z)]).expect("passage runs");
    assert!(
        out.stats.contact_loss_steps == 0 && out.stats.max_newton_iterations < 30,
        "{:?}",
        out.stats
    );
    let w = &out.rails[0].1;
    BINS.iter()
        .map(|&j| dft_bin(w, j) / dft_bin(&z, j))
        .collect()
}

fn db(a: Complex64, b: Complex64) -> f64 {
    20.0 * (a.norm() / b.norm()).log10()
}

/// Runs the comparison of the reduced case and returns (per variant, per bin) the dB and
/// phase difference of H against the given linear passage.
fn compare(name: &str, s: &Scenario, lin: &LinearPassage, h: &[Complex64]) -> Vec<(f64, f64)> {
    BINS.iter()
        .zip(h)
        .map(|(&j, ht)| {
            let hl = lin.transfer(j as f64 / 0.8);
            let (d, p) = (db(*ht, hl), (ht / hl).arg());
            println!(
                "{name:34} λ {:5.1} mm f {:5.1} Hz | lin {:.3e} {:+.2} rad (rate {:+6.1}) | td {:.3e} {:+.2} rad (rate {:+6.1}) | {d:+.2} dB {p:+.2} rad",
                800.0 / j as f64,
                s.speed_m_s() * j as f64 / 0.8,
                hl.norm(),
                hl.arg(),
                -8.686e5 * hl.re,
                ht.norm(),
                ht.arg(),
                -8.686e5 * ht.re,
            );
            (d, p)
        })
        .collect()
}

/// The "structure term": what carries the gap between the time-domain passage (online
/// Hertz + Polach law, 1 µm multi-sine on DFT bins) and `LinearPassage::transfer`.
/// References: the linear passage on the same scenario, as built and with the effect
/// `flexible_sleepers` (bending × 1e6, i.e. the rigid sleeper of the FE track, lateral
/// coupling on: one sleeper body under both rails, as `track::TrackModel` has it).
/// Measured (this file), TD vs linear as built, 80/61.5/50/40 mm:
/// −3.15/+1.77/−0.08/−1.99 dB, −0.23/+0.54/−0.08/+0.15 rad. Taking out the TD's
/// longitudinal/torsional dynamics moves H by ≤ 0.15 dB, 0.03 rad (not the cause). With the
/// rigid sleeper in the linear passage: −1.75/−0.89/−1.85/−1.96 dB, +0.02/−0.06/−0.01/+0.10
/// rad (the phase gap is gone: the lateral sleeper coupling is the structure term); with
/// also the Coulomb law at the full-sliding contact in the TD passage (the linear passage's
/// full-sliding tangents instead of Polach's residual slope ∂T/∂η = −36 kN): −0.42/−0.01/
/// −0.31/−1.38 dB, −0.09/−0.05/−0.10/−0.05 rad. Tolerances: the trivial causes: the same
/// steady state exactly, the same wear law (steady wear within 1 %: measured 0.54 %, Polach's
/// steady force against FASTSIM's); both terms removed, |H|
/// within 1 dB at 50–80 mm and 2 dB at 40 mm (the vertical track receptance, FE Timoshenko
/// vs Euler–Bernoulli beam, differs by 0.6–1.1 dB: `rail_receptance_comparison`), phase within
/// 0.15 rad; the default models' 61.5 mm phase gap above 0.4 rad and the rigid-sleeper one
/// below 0.15 rad (the finding: the sleeper coupling carries the phase gap); the
/// longitudinal dynamics below 0.5 dB / 0.05 rad.
#[test]
fn lateral_sleeper_coupling_and_sliding_tangent_carry_the_gap() {
    let s = reduced();
    let lin = LinearPassage::new(&s, Rail::Low).expect("linear passage");
    let lin_rigid = LinearPassage::new(
        &reduced_with(json!({ "flexible_sleepers": { "enabled": true,
            "bending_stiffness_factor": 1.0e6, "lateral_coupling": 1.0 } })),
        Rail::Low,
    )
    .expect("linear passage, rigid sleeper");
    // Trivial causes: the same operating point and the same wear law.
    let td = TimeDomainPassage::with_options(&s, CreepLaw::Polach, NonHertzian::Off)
        .expect("passage plans");
    let st_td = td
        .steady()
        .into_iter()
        .find(|c| c.rail == Rail::Low)
        .expect("low rail");
    let st_lin = lin.steady().into_iter().next().expect("steady");
    assert_eq!(
        st_td, st_lin,
        "steady contact of the low rail: TD vs linear"
    );
    assert!(
        st_lin.full_sliding,
        "the low-rail contact slides (T/µN {})",
        st_lin.traction_ratio
    );
    let w_td = td
        .steady_wear_per_passage_m(Rail::Low)
        .expect("steady wear");
    let w_lin = lin.mean_wear_per_passage_m();
    println!("steady wear per passage: TD {w_td:.6e} m, linear {w_lin:.6e} m");
    for t in lin.creep_tangents().expect("tangents") {
        println!(
            "∂T/∂η at the low-rail contact: linear passage {:.0} N, Polach {:.0} N, exact theory {:.0} N",
            t.t_eta_model_n, t.t_eta_polach_n, t.t_eta_exact_n
        );
    }
    // Polach and FASTSIM give the same steady force to < 1 %, the linear passage takes
    // FASTSIM's: equal steady wear to the creep laws' steady difference.
    assert!(
        ((w_td - w_lin) / w_lin).abs() < 1e-2,
        "steady wear TD {w_td:e} vs linear {w_lin:e} (tol 1 %)"
    );
    let coulomb = GapSwitches {
        full_sliding_coulomb: true,
        ..GapSwitches::MODEL
    };
    let no_long = GapSwitches {
        longitudinal_dynamics: false,
        ..GapSwitches::MODEL
    };
    let h_model = td_h(&s, GapSwitches::MODEL);
    let h_coulomb = td_h(&s, coulomb);
    let h_no_long = td_h(&s, no_long);
    let base = compare("TD model vs linear", &s, &lin, &h_model);
    let rigid = compare("TD model vs linear rigid sleeper", &s, &lin_rigid, &h_model);
    let both = compare(
        "TD Coulomb vs linear rigid sleeper",
        &s,
        &lin_rigid,
        &h_coulomb,
    );
    for (k, (a, b)) in h_no_long.iter().zip(&h_model).enumerate() {
        let (d, p) = (db(*a, *b), (a / b).arg());
        println!(
            "longitudinal dynamics off vs on, bin {}: {d:+.3} dB {p:+.3} rad",
            BINS[k]
        );
        assert!(
            d.abs() < 0.5 && p.abs() < 0.05,
            "bin {}: longitudinal dynamics move H by {d:.2} dB {p:.3} rad (tol 0.5 dB, 0.05 rad)",
            BINS[k]
        );
    }
    assert!(
        base[1].1.abs() > 0.4 && rigid[1].1.abs() < 0.15,
        "61.5 mm phase gap: default models {:.2} rad (expected > 0.4), with the rigid sleeper \
         {:.2} rad (tol 0.15)",
        base[1].1,
        rigid[1].1
    );
    for (k, (d, p)) in both.iter().enumerate() {
        let tol_db = if BINS[k] == 20 { 2.0 } else { 1.0 };
        assert!(
            d.abs() < tol_db && p.abs() < 0.15,
            "bin {} ({:.1} mm): TD Coulomb vs linear rigid sleeper {d:.2} dB {p:.2} rad (tol \
             {tol_db} dB, 0.15 rad)",
            BINS[k],
            800.0 / BINS[k] as f64
        );
    }
}

/// The rail receptances at the contact: the time-domain passage's track (finite,
/// discretely supported FE Timoshenko track, modal model as stepped, one rigid sleeper under
/// both rails) averaged over one sleeper bay at the measured segment, against the linear
/// passage's Euler–Bernoulli beam on the smeared support (independent half sleepers).
/// Measured: 104–208 Hz: vertical point +0.6..+1.0 dB, phase within 0.07 rad,
/// cross-rail 4 % of the point receptance; lateral point −2.2..+3.2 dB, phase +0.1..+0.6
/// rad, cross-rail 23–71 % of the point receptance (the linear passage has none without
/// `flexible_sleepers`). Pinned: vertical point within 1.5 dB / 0.15 rad; the TD lateral
/// cross-rail receptance above 20 % of its point receptance at 104–208 Hz (the structural
/// difference that carries the phase gap, see the test above).
#[test]
fn rail_receptance_comparison() {
    use crate::engine::track::TrackDirection;
    let s = reduced();
    let lin = LinearPassage::new(&s, Rail::Low).expect("linear passage");
    let p = TimeDomainPassage::with_options(&s, CreepLaw::Polach, NonHertzian::Off)
        .expect("passage plans");
    let track = p.structure().track().clone();
    let spacing = s.spec().track.sleeper_spacing_m;
    let x0 = p.measured_start_m();
    for &f in &[104.2, 135.4, 166.7, 208.3, 300.0] {
        let (wm, lz, ly) = lin.receptances(f).expect("linear receptances");
        for (dir, l) in [
            (TrackDirection::Vertical, lz),
            (TrackDirection::Lateral, ly),
        ] {
            let mut vals = Vec::new();
            let mut cross = Vec::new();
            for k in 0..16 {
                let x = x0 + spacing * k as f64 / 16.0;
                let a = track.rail_point(0, x).expect("point");
                let b = track.rail_point(1, x).expect("point");
                vals.push(track.receptance(dir, &a, &a, f).expect("receptance"));
                cross.push(track.receptance(dir, &b, &a, f).expect("receptance"));
            }
            let mean: Complex64 = vals.iter().sum::<Complex64>() / vals.len() as f64;
            let cmean: Complex64 = cross.iter().sum::<Complex64>() / cross.len() as f64;
            let (lo, hi) = vals.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
                (lo.min(v.norm()), hi.max(v.norm()))
            });
            match dir {
                TrackDirection::Vertical => assert!(
                    db(mean, l).abs() < 1.5 && (mean / l).arg().abs() < 0.15,
                    "{f} Hz vertical: TD {mean} vs linear {l} (tol 1.5 dB, 0.15 rad)"
                ),
                TrackDirection::Lateral if f < 250.0 => assert!(
                    cmean.norm() > 0.2 * mean.norm(),
                    "{f} Hz lateral: TD cross-rail {cmean} vs point {mean} (expected > 20 %)"
                ),
                TrackDirection::Lateral => {}
            }
            println!(
                "f {f:6.1} Hz {dir:?}: linear {:.3e} {:+.2} | TD bay mean {:.3e} {:+.2} ({:+.2} dB; |.| over bay {:.3e}..{:.3e}) | TD cross-rail {:.3e} {:+.2} | wheel z_e z_e {:.3e} y_e y_e {:.3e} z_e y_e {:.3e}",
                l.norm(),
                l.arg(),
                mean.norm(),
                mean.arg(),
                db(mean, l),
                lo,
                hi,
                cmean.norm(),
                cmean.arg(),
                wm[0][0].norm(),
                wm[1][1].norm(),
                wm[0][1].norm()
            );
        }
    }
}

/// The validate split's scenario (`validate --passage-model`: stockholm-r120 with the
/// numerics of stockholm-r120-year-td, ISO 3095 roughness, low rail): growth rate of the
/// fastest DFT bin per band [dB/1e5 passages], −8.686e5·Re(ŵ/r̂) as simulate.rs
/// `band_rate_db_per_1e5`, for the linear passage (as built, and with the rigid sleeper
/// coupling the rails) and the TD online law at 0.01 × roughness (as built, and with the
/// Coulomb law at full sliding); then the same over a 1 µm multi-sine on one bin per band.
/// Measured: fastest bin 40/50/80 mm, 63 mm band mean: linear 79.4/58.3/−7.2,
/// −16.4 (the validate split's numbers); linear rigid sleeper 80.9/64.9/−3.3, −37.4; TD law
/// ×0.01 65.4/43.7/−0.4, −34.6; TD Coulomb 86.1/73.2/+7.4, −35.1. Multi-sine 40/50/62.5/80
/// mm: linear 60.8/−25.0/−14.7/−17.9, rigid sleeper 59.7/−21.9/−37.1/−8.2, TD 45.9/−17.2/
/// −33.1/−7.0, TD Coulomb 51.7/−8.9/−36.2/−5.2. The rate −8.686e5 |H| cos(arg H) moves by
/// 8.686e5 |H| |sin(arg H)| per radian of phase: ≈ 126 dB/1e5 per rad at 50 mm (arg H near
/// −π/2), 18–29 at 40/63/80 mm, so the 0.10 rad left at 50 mm is 13 dB/1e5. Diagnostic
/// (`--ignored --nocapture`, ≈ 15 s dev).
#[test]
#[ignore]
fn validate_split_fastest_bins() {
    use crate::engine::growth;
    use crate::engine::spectrum::SpectrumPlan;
    let p = crate::engine::presets::resolve_preset("stockholm-r120-year-td").expect("preset");
    let nm = &p["numerics"];
    let numerics = json!({
        "passage_model": "time_domain",
        "segment_length_m": nm["segment_length_m"], "dx_m": nm["dx_m"],
        "time_step_s": nm["time_step_s"], "contact_grid_nx": nm["contact_grid_nx"],
        "contact_grid_ny": nm["contact_grid_ny"],
    });
    let scen = |effects: serde_json::Value| {
        scenario::resolve(&ScenarioRequest {
            preset: Some("stockholm-r120".into()),
            overrides: Some(json!({ "numerics": numerics, "effects": effects })),
            outputs: None,
        })
        .expect("scenario")
    };
    let s = scen(json!({}));
    let init = growth::initial_state(&s).expect("initial state");
    let ri = init
        .rails
        .iter()
        .position(|(r, _)| *r == Rail::Low)
        .expect("low rail evaluated");
    let (n, dx) = (init.rails[ri].1.len(), init.dx_m);
    let plan = SpectrumPlan::new(n, dx);
    let len = plan.length_m();
    let bands = [0.04, 0.05, 0.063, 0.08];
    let bins_of = |c: f64| -> Vec<usize> {
        let e = (10.0 * (1.0 / c).log10()).round();
        let exact = 10f64.powf(e / 10.0);
        let (lo, hi) = (exact * 10f64.powf(-0.05), exact * 10f64.powf(0.05));
        (1..=n / 2)
            .filter(|&j| {
                let k = j as f64 / len;
                k >= lo && k < hi
            })
            .collect()
    };
    let r_hat = plan.forward(&init.rails[ri].1);
    // (fastest bin, band mean −8.686e5 Re Σ H|r̂|² / Σ|r̂|²) per band.
    let fastest = |h: &dyn Fn(usize) -> Complex64| -> Vec<(f64, f64)> {
        bands
            .iter()
            .map(|&c| {
                let js = bins_of(c);
                let f = js
                    .iter()
                    .map(|&j| -8.686e5 * h(j).re)
                    .fold(f64::NEG_INFINITY, f64::max);
                let num: f64 = js.iter().map(|&j| h(j).re * r_hat[j].norm_sqr()).sum();
                let den: f64 = js.iter().map(|&j| r_hat[j].norm_sqr()).sum();
                (
                    (f * 10.0).round() / 10.0,
                    (-8.686e5 * num / den * 10.0).round() / 10.0,
                )
            })
            .collect()
    };
    for (name, eff) in [
        ("linear", json!({})),
        (
            "linear, rigid sleeper lat.",
            json!({ "flexible_sleepers": { "enabled": true, "bending_stiffness_factor": 1.0e6, "lateral_coupling": 1.0 } }),
        ),
    ] {
        let lin = LinearPassage::new(&scen(eff), Rail::Low).expect("linear");
        let r = fastest(&|j| lin.transfer(plan.wavenumber_per_m(j)));
        println!("{name:32} 40/50/63/80 mm (fastest bin, band mean) {r:?}");
    }
    println!(
        "rails with roughness: {:?}",
        init.rails.iter().map(|(r, _)| *r).collect::<Vec<_>>()
    );
    let coulomb = GapSwitches {
        full_sliding_coulomb: true,
        ..GapSwitches::MODEL
    };
    for (name, gap, other) in [
        ("TD law x0.01", GapSwitches::MODEL, true),
        ("TD law x0.01, Coulomb", coulomb, true),
        ("TD law x0.01, low rail only", GapSwitches::MODEL, false),
        ("TD x0.01, Coulomb, low only", coulomb, false),
    ] {
        let mut td = TimeDomainPassage::with_creep_law(&s, CreepLaw::Polach).expect("td");
        td.set_gap_switches(gap);
        let small: Vec<(Rail, Vec<f64>)> = init
            .rails
            .iter()
            .map(|(r, z)| {
                let f = if other || *r == Rail::Low { 0.01 } else { 0.0 };
                (*r, z.iter().map(|x| f * x).collect())
            })
            .collect();
        let zs: Vec<(Rail, &[f64])> = small.iter().map(|(r, z)| (*r, &z[..])).collect();
        let out = td.run(&zs).expect("td runs");
        let w = &out.rails[ri].1;
        let m = w.iter().sum::<f64>() / w.len() as f64;
        let w_hat = plan.forward(&w.iter().map(|x| x - m).collect::<Vec<_>>());
        let r = fastest(&|j| w_hat[j] / (0.01 * r_hat[j]));
        println!("{name:32} 40/50/63/80 mm (fastest bin, band mean) {r:?}");
    }
    // The same scenario over a 1 µm multi-sine on one bin per band (no broadband mixing,
    // no high-rail roughness): rate −8.686e5 Re H per bin.
    let bins: Vec<usize> = [0.04, 0.05, 0.0625, 0.08]
        .iter()
        .map(|l| (len / l).round() as usize)
        .collect();
    let z = multisine(n, &bins, 1e-6);
    let rate = |h: Complex64| (-8.686e5 * h.re * 10.0).round() / 10.0;
    for (name, eff) in [
        ("linear", json!({})),
        (
            "linear, rigid sleeper lat.",
            json!({ "flexible_sleepers": { "enabled": true, "bending_stiffness_factor": 1.0e6, "lateral_coupling": 1.0 } }),
        ),
    ] {
        let lin = LinearPassage::new(&scen(eff), Rail::Low).expect("linear");
        let r: Vec<f64> = bins
            .iter()
            .map(|&j| rate(lin.transfer(j as f64 / len)))
            .collect();
        println!("multi-sine {name:32} 40/50/62.5/80 mm {r:?}");
    }
    for (name, gap) in [("TD law", GapSwitches::MODEL), ("TD law, Coulomb", coulomb)] {
        let mut td = TimeDomainPassage::with_creep_law(&s, CreepLaw::Polach).expect("td");
        td.set_gap_switches(gap);
        let zs: Vec<(Rail, &[f64])> = vec![(Rail::Low, &z[..])];
        let out = td.run(&zs).expect("td runs");
        let w = &out.rails[ri].1;
        let r: Vec<f64> = bins
            .iter()
            .map(|&j| rate(dft_bin(w, j) / dft_bin(&z, j)))
            .collect();
        println!("multi-sine {name:32} 40/50/62.5/80 mm {r:?}");
    }
}
