//! Effects registry wiring (DESIGN.md §3.8) and the reference findings the linear passage
//! reproduces, at reduced size (2 m segment, few steps, the kinematic steady state and the
//! modal-list wheelset so the file runs in about a second; `corrugation validate` runs the
//! full model with the curving solver and the FE wheelset). Findings not reproduced are
//! reported by `validate`, not asserted here.

use corrugation::engine::effects;
use corrugation::engine::growth::{self, Rail};
use corrugation::engine::observer::CollectingObserver;
use corrugation::engine::passage::LinearPassage;
use corrugation::engine::scenario::{self, Scenario, ScenarioRequest};
use serde_json::{Value, json};

fn scenario(preset: &str, overrides: Value) -> Scenario {
    let mut ov = json!({ "numerics": { "segment_length_m": 2.0, "dx_m": 1.0e-3,
                                       "steady_state": "kinematic_estimate" },
                         "vehicle": { "wheelset_model": "modal_list" } });
    scenario::merge_patch(&mut ov, &overrides);
    scenario::resolve(&ScenarioRequest {
        preset: Some(preset.into()),
        overrides: Some(ov),
        outputs: None,
    })
    .expect("scenario")
}

fn low(s: &Scenario) -> LinearPassage {
    LinearPassage::new(s, Rail::Low).expect("passage")
}

/// Every registered effect, switched from its default state (with a parameter that is not
/// neutral), changes the passage's transfer function or — plastic flow — the profile. A
/// registry entry that nothing reads would fail here.
#[test]
fn every_effect_is_wired() {
    for e in effects::registry() {
        if e.name == "plastic_flow" {
            continue;
        }
        let mut setting = json!({ "enabled": !e.enabled_by_default });
        if e.name == "rail_pad_stiffness" {
            setting["scale"] = json!(2.0);
        }
        if e.name == "wear_regimes" {
            setting["threshold_n_per_mm2"] = json!(2.0);
        }
        // The creep-force lag acts on the creepage-driven part of the force, which vanishes in
        // full sliding; test it where the low rail has an adhesion zone (soft bogie).
        let preset = if e.name == "non_steady_contact" {
            "stockholm-r120-soft"
        } else {
            "stockholm-r120"
        };
        let reference = scenario(preset, json!({}));
        let h0: Vec<_> = [0.1, 0.08, 0.05, 0.045, 0.02, 0.008]
            .iter()
            .map(|l| low(&reference).transfer(1.0 / l))
            .collect();
        let s = scenario(preset, json!({ "effects": { e.name: setting } }));
        let h1: Vec<_> = [0.1, 0.08, 0.05, 0.045, 0.02, 0.008]
            .iter()
            .map(|l| low(&s).transfer(1.0 / l))
            .collect();
        let changed = h0
            .iter()
            .zip(&h1)
            .any(|(a, b)| (a - b).norm() > 1e-3 * a.norm());
        assert!(changed, "effect {} does not change H", e.name);
    }
}

/// Plastic flow bounds crests and troughs alike by the saturation amplitude (field: plastic
/// flow of similar depth on peaks and troughs, thesis-facts.md). Tolerance: the mean removed
/// after the flattening shifts the profile by less than the saturation amplitude, so |z| < 2 z_s.
#[test]
fn plastic_flow_limits_the_crests() {
    let sat = 5.0e-6;
    let crest = |enabled: bool| {
        let s = scenario(
            "stockholm-r120",
            json!({ "max_wear_steps": 120, "evaluate": { "rails": ["high"] },
                    "effects": { "plastic_flow": { "enabled": enabled,
                                                   "saturation_amplitude_m": sat } } }),
        );
        let mut obs = CollectingObserver::default();
        growth::run(&s, None, &mut obs).expect("run");
        let z = obs.iterations.last().expect("iterations").state.rails[0]
            .1
            .clone();
        z.iter().map(|x| x.abs()).fold(0.0, f64::max)
    };
    let (free, flattened) = (crest(false), crest(true));
    assert!(
        free > 2.0 * sat,
        "without plastic flow the amplitude grows: {free} m"
    );
    // tanh keeps |z| < sat before the mean is removed; the mean shift is below sat.
    assert!(
        flattened < 2.0 * sat,
        "largest |z| {flattened} m vs saturation {sat} m (symmetric tanh)"
    );
}

/// thesis-facts.md, curving: "longitudinal primary stiffness × 0.01 ... no corrugation
/// growth". Criterion: no band in 4-14 cm grows on the low rail over the run (tolerance
/// 0 dB). (The companion finding "friction 0.3: the roughness is worn off" is not reproduced
/// by the linear passage — one band grows — and is reported by `validate`, not asserted.)
#[test]
fn soft_bogie_wears_the_roughness_off() {
    for preset in ["stockholm-r120-soft"] {
        let s = scenario(
            preset,
            json!({ "max_wear_steps": 10, "evaluate": { "rails": ["low"] } }),
        );
        let init = growth::initial_state(&s).expect("init");
        let plan =
            corrugation::engine::spectrum::SpectrumPlan::new(init.rails[0].1.len(), init.dx_m);
        let l0 = plan.band_levels_db(&init.rails[0].1);
        let mut obs = CollectingObserver::default();
        growth::run(&s, None, &mut obs).expect("run");
        let l1 = &obs.iterations.last().expect("it").rails[0].roughness_level_db;
        let axes = growth::output_axes(&s);
        for (i, c) in axes.band_centres_m.iter().enumerate() {
            if (0.04..=0.125).contains(c) {
                assert!(
                    l1[i] <= l0[i],
                    "{preset}: band {c} m grew {} dB",
                    l1[i] - l0[i]
                );
            }
        }
    }
}

/// thesis-facts.md: |H| peaks near 110 Hz and 180 Hz traced to the first symmetric and
/// antisymmetric bending modes. Criterion: a local |H| maximum within ±15 % of each
/// frequency on the low rail, and leaving that mode out lowers |H| there by > 1.5 dB. (With
/// the other wheel tied to its rail — Hertz spring to the track, flange spring at the high
/// rail — the peak is a coupled wheelset-track mode and the listed mode is one part of it:
/// leaving the antisymmetric mode out lowered the 180 Hz peak by 2.2 dB when this bound was
/// set; with a free other wheel it was > 3 dB.)
#[test]
fn transfer_peaks_are_carried_by_the_bending_modes() {
    let s = scenario("stockholm-r120", json!({}));
    let m = low(&s);
    let v = s.speed_m_s();
    let lam = corrugation::engine::spectrum::transfer_wavelengths_m();
    let mag: Vec<f64> = lam.iter().map(|l| m.transfer(1.0 / l).norm()).collect();
    // The 110 Hz peak is not reproduced with the other wheel coupled (it moves to ≈ 130 Hz,
    // the symmetric mode stiffened by the other wheel's contact with the track); `validate`
    // reports it.
    let (f, mode) = (180.0, "first_antisymmetric_bending");
    let peak = (1..mag.len() - 1)
        .filter(|&i| mag[i] > mag[i - 1] && mag[i] >= mag[i + 1])
        .find(|&i| ((v / lam[i]) / f - 1.0).abs() < 0.15);
    let i = peak.unwrap_or_else(|| panic!("no |H| peak within 15 % of {f} Hz"));
    let k = 1.0 / lam[i];
    let drop = 20.0 * (m.transfer_without_mode(k, mode).norm() / m.transfer(k).norm()).log10();
    assert!(
        drop < -1.5,
        "{mode} carries the {f} Hz peak: {drop:.1} dB (bound -1.5 dB)"
    );
}

/// Issue 5 numerics: halving the wear step changes the corrugation-band levels < 1 dB.
#[test]
fn halving_the_wear_step_changes_levels_by_less_than_1_db() {
    let ov = |f: f64, n: u32| {
        json!({ "max_wear_steps": n, "evaluate": { "rails": ["low"] },
                "iterations": { "days": 10.0, "max_change_fraction": f } })
    };
    let run = |s: &Scenario| {
        let mut obs = CollectingObserver::default();
        growth::run(s, None, &mut obs).expect("run");
        obs.iterations.last().expect("it").clone()
    };
    let a = run(&scenario("stockholm-r120", ov(0.05, 200)));
    let b = run(&scenario("stockholm-r120", ov(0.025, 400)));
    assert!((a.days - 10.0).abs() < 1e-9 && (b.days - 10.0).abs() < 1e-9);
    let axes = growth::output_axes(&scenario("stockholm-r120", json!({})));
    for (i, c) in axes.band_centres_m.iter().enumerate() {
        if (0.04..=0.125).contains(c) {
            let d = (a.rails[0].roughness_level_db[i] - b.rails[0].roughness_level_db[i]).abs();
            assert!(d < 1.0, "band {c}: {d} dB");
        }
    }
}

/// STYLE: non-convergence is returned as data, never silently. The soft bogie's curving
/// equilibrium does not converge in this build (bogie::curving residual in the trailing roll
/// moment); with `curving_solver_or_estimate` the kinematic estimate is used and the solver's
/// error is recorded in every steady contact; with `curving_solver` it is an error.
#[test]
fn curving_fallback_is_recorded_not_silent() {
    let resolve = |mode: &str| {
        scenario::resolve(&ScenarioRequest {
            preset: Some("stockholm-r120-soft".into()),
            overrides: Some(json!({ "numerics": { "steady_state": mode } })),
            outputs: None,
        })
        .expect("scenario")
    };
    let strict =
        corrugation::engine::passage::steady_contacts(&resolve("curving_solver"), Rail::Low);
    let fallback = corrugation::engine::passage::steady_contacts(
        &resolve("curving_solver_or_estimate"),
        Rail::Low,
    )
    .expect("fallback");
    match strict {
        Err(e) => {
            for (_, c) in &fallback {
                assert!(
                    c.source.starts_with("kinematic_estimate (curving solver:")
                        && c.source.contains("did not converge"),
                    "fallback recorded: {}",
                    c.source
                );
            }
            assert!(
                e.to_string().contains("residual"),
                "error carries the residual: {e}"
            );
        }
        Ok(v) => {
            // The solver converged (a later curving build): then no fallback may be reported.
            assert!(fallback.iter().all(|(_, c)| c.source == "curving_solver"));
            assert!(v.iter().all(|(_, c)| c.source == "curving_solver"));
        }
    }
}

/// Mean growth rate −Re H over the 1/3-octave band centred on `centre_m` (9 points).
fn band_growth(p: &LinearPassage, centre_m: f64) -> f64 {
    (0..9)
        .map(|j| {
            let lam = centre_m * 2f64.powf((j as f64 - 4.0) / 24.0);
            -p.transfer(1.0 / lam).re
        })
        .sum::<f64>()
        / 9.0
}

/// The link the track sets in the growth chain (issue 5 diagnosis; thesis-facts.md: growth
/// needs arg H near π, the wear in the troughs): at the 80 mm band (104 Hz at 30 km/h) the
/// dynamic normal force of the stockholm-r120 preset leads the irregularity by ≈ +π/2
/// (tests/structures_track.rs `normal_force_phase_across_documented_tracks`), and the band
/// wears off. A stiffer support (ballast 137.75 MN/m / 58.8 kN·s/m, Zhai et al. 2004's
/// upper layer without its mass: a mechanism probe OUTSIDE the documented 40–100 MN/m, not a
/// calibration) brings N within 0.7 rad of in phase and the same band
/// grows. Full model (FE wheelset, curving solver), transfer function only. Tolerances: the
/// preset's arg N/r > 1.2 rad and −Re H(80 mm) < 0; the probe's arg N/r < 0.7 rad and
/// −Re H(80 mm) > 0 (measured: +1.50 → +0.41 rad; −1.6e-5 → +1.7e-5 per passage).
#[test]
fn the_80mm_band_follows_the_phase_of_the_normal_force() {
    let full = |ov: Value| {
        scenario::resolve(&ScenarioRequest {
            preset: Some("stockholm-r120".into()),
            overrides: Some(ov),
            outputs: None,
        })
        .expect("scenario")
    };
    let base = full(json!({}));
    let stiff = full(json!({ "track": { "ballast_stiffness_n_m": 1.3775e8,
                                        "ballast_damping_n_s_m": 5.88e4 } }));
    let f = 104.0;
    let (pb, ps) = (low(&base), low(&stiff));
    let arg =
        |p: &LinearPassage, s: &Scenario| p.transfer_terms(f / s.speed_m_s())[0].normal_force.arg();
    let (ab, as_) = (arg(&pb, &base), arg(&ps, &stiff));
    let (gb, gs) = (band_growth(&pb, 0.08), band_growth(&ps, 0.08));
    eprintln!("80 mm: preset arg N/r {ab:+.2}, -Re H {gb:.2e}; stiff support {as_:+.2}, {gs:.2e}");
    assert!(
        ab > 1.2 && gb < 0.0,
        "preset: arg N/r {ab:+.2} rad (want > 1.2), -Re H(80 mm) {gb:.2e} (want < 0)"
    );
    assert!(
        as_ < 0.7 && gs > 0.0,
        "stiff support: arg N/r {as_:+.2} rad (want < 0.7), -Re H(80 mm) {gs:.2e} (want > 0)"
    );
}

/// Issue 5 physics: the creep-force tangent in full sliding. Kalker's exact steady theory
/// (contact::tangential, 32 × 32 grid over the Hertz ellipse) at the stockholm-r120 low-rail
/// operating point of the leading wheelset (curving solver, µ 0.6) is in full sliding
/// (T/µN > 0.999) with ∂T/∂η ≈ −0.5 kN; FASTSIM (elliptic bound, 40 × 40 and 400 × 100) and
/// Polach keep a leading-edge stick zone and give ≈ −37 kN: an artefact of the saturating
/// laws (≥ 20× the exact slope, asserted). The tangent the linear passage uses must follow
/// the exact theory: within 20 % of the rotation term µN ξ²/γ³ (the physical creep damper
/// left in full sliding) of the exact slope.
#[test]
fn full_sliding_tangent_follows_the_exact_theory() {
    let s = scenario::resolve(&ScenarioRequest {
        preset: Some("stockholm-r120".into()),
        overrides: Some(json!({ "evaluate": { "rails": ["low"] } })),
        outputs: None,
    })
    .expect("scenario");
    let p = LinearPassage::new(&s, Rail::Low).expect("passage");
    let t = &p.creep_tangents().expect("tangents")[0];
    assert!(
        t.traction_ratio_exact > 0.999,
        "exact theory T/µN {} (full sliding expected, > 0.999)",
        t.traction_ratio_exact
    );
    for (law, slope) in [
        ("FASTSIM 40x40", t.t_eta_fastsim_grid_n),
        ("FASTSIM 400x100", t.t_eta_fastsim_fine_n),
        ("Polach", t.t_eta_polach_n),
    ] {
        assert!(
            slope.abs() > 20.0 * t.t_eta_exact_n.abs(),
            "{law}: dT/deta {slope:.0} N vs exact {:.0} N (artefact of >= 20x expected)",
            t.t_eta_exact_n
        );
    }
    let err = (t.t_eta_model_n - t.t_eta_exact_n).abs();
    assert!(
        err < 0.2 * t.direction_term_full_sliding_n,
        "passage dT/deta {:.0} N vs exact {:.0} N: off by {err:.0} N, tolerance 20 % of \
         muN xi^2/gamma^3 = {:.0} N",
        t.t_eta_model_n,
        t.t_eta_exact_n,
        t.direction_term_full_sliding_n
    );
}

/// Issue 5 physics: passivity bound of the creepage wear term. With the lateral loop reduced
/// (no creep damper, no other-wheel flange tie, no vertical-lateral cross receptance), the
/// path of this wheel's own lateral force is G_e = i(ω/v) A_11 Q, Q = −q_P P, so its wear
/// wear_creepage_via[1] = −(w_η q_P / v) Y P with Y = iω A_11 the lateral point mobility of
/// wheelset + rail (the other wheel's lateral force, driven by its bounce/roll-coupled
/// normal force, is a separate path). Passivity (Re Y ≥ 0) and w_η q_P > 0 (both carry the sign of η) give
/// Re(wear_creepage / P) ≤ 0 — this path always moves wear into the troughs in phase with
/// the normal force — and |q_P| = |c_y ∂T/∂N| ≤ µ bounds it:
/// |wear_creepage| ≤ |w_η| µ |Y| |P| / v. Checked at µ 0.6 and 0.3, 40-400 Hz, to 1e-9
/// relative; and the full chain's decomposition closes (Σ paths = wear_creepage, Σ terms =
/// H) to 1e-9.
#[test]
fn creepage_wear_obeys_the_passivity_bound() {
    use corrugation::engine::passage::ChainSwitches;
    let reduced = ChainSwitches {
        lateral_creep_modulation: 1.0,
        creep_damper: 0.0,
        other_flange: false,
        vertical_lateral_coupling: false,
    };
    for mu in [0.6, 0.3] {
        let s = scenario(
            "stockholm-r120",
            json!({ "friction": { "low_rail": mu, "high_rail_crown": mu },
                    "effects": { "contact_filter": { "enabled": false } } }),
        );
        let p = low(&s);
        let v = s.speed_m_s();
        for i in 0..=36 {
            let f = 40.0 * 10f64.powf(i as f64 / 36.0);
            let c = &p.creepage_chain_with(f / v, &reduced)[0];
            let y = c.lateral_mobility_m_s_per_n;
            assert!(
                y.re >= 0.0,
                "mu {mu}, {f:.0} Hz: Re Y {} < 0 (not passive)",
                y.re
            );
            let own = c.wear_creepage_via[1];
            let r = own / c.normal_force;
            assert!(
                r.re <= 1e-9 * r.norm(),
                "mu {mu}, {f:.0} Hz: Re(own-force creepage wear / P) = {:.3e} > 0",
                r.re
            );
            let bound = c.w_eta_m.abs() * mu * y.norm() * c.normal_force.norm() / v;
            assert!(
                own.norm() <= bound * (1.0 + 1e-9),
                "mu {mu}, {f:.0} Hz: |own-force creepage wear| {:.3e} > bound |w_eta| mu |Y| \
                 |P| / v = {bound:.3e}",
                own.norm()
            );
            let full = &p.creepage_chain(f / v)[0];
            let paths: rustfft::num_complex::Complex64 = full.wear_creepage_via.iter().sum();
            assert!(
                (paths - full.wear_creepage).norm() <= 1e-9 * full.wear_creepage.norm(),
                "{f:.0} Hz: creepage paths do not close"
            );
            let sum = full.wear_via_normal_force
                + full.wear_via_slip_tangent
                + full.wear_creepage
                + full.wear_contact_point_shift;
            assert!(
                (sum - full.total).norm() <= 1e-9 * full.total.norm()
                    && (full.total - p.transfer(f / v)).norm() <= 1e-9 * full.total.norm(),
                "{f:.0} Hz: wear terms do not add up to H"
            );
        }
    }
}
