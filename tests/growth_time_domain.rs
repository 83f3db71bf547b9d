//! The time-domain passage (issue 5, DESIGN.md §3.6) and the growth loop that runs it:
//! small-amplitude agreement with the linear frequency-domain model, numerical convergence
//! (halving the time step and the contact grid), bit-identical reruns and resume, typed
//! errors for bad numerics. Reduced sizes (0.8 m segment, 30-bay track, leading wheelset on
//! the low rail) so the file stays well under a minute in the dev profile.

mod common;

use corrugation::engine::growth::{self, GrowthState, IterationRecord, Rail};
use corrugation::engine::observer::CollectingObserver;
use corrugation::engine::passage::LinearPassage;
use corrugation::engine::passage::{CreepLaw, NonHertzian, PostOptions, TimeDomainPassage};
use corrugation::engine::scenario::{self, Scenario, ScenarioError, ScenarioRequest};
use corrugation::engine::spectrum::SpectrumPlan;
use corrugation::engine::spectrum::{dft_bin, multisine};
use rustfft::num_complex::Complex64;
use serde_json::{Value, json};

fn resolve(overrides: Value) -> Result<Scenario, ScenarioError> {
    scenario::resolve(&ScenarioRequest {
        preset: Some("stockholm-r120".into()),
        overrides: Some(overrides),
        outputs: None,
    })
}

/// The reduced time-domain scenario: 0.8 m of rail (holds whole periods of 50 and 80 mm),
/// 30 sleeper bays (19.5 m of track, enough for run-in, wheelbase and margins), low rail.
fn reduced(extra: Value) -> Scenario {
    let mut ov = json!({
        "max_wear_steps": 3,
        "track": { "bays": 30 },
        "evaluate": { "rails": ["low"] },
        "numerics": { "passage_model": "time_domain", "segment_length_m": 0.8,
                      "dx_m": 5.0e-4, "time_step_s": 2.0e-5,
                      "contact_grid_nx": 12, "contact_grid_ny": 12 },
        "outputs": { "profiles_every": 1, "profile_dx_m": 2.0e-3 }
    });
    merge(&mut ov, &extra);
    resolve(ov).expect("reduced time-domain scenario resolves")
}

fn merge(a: &mut Value, b: &Value) {
    match (a, b) {
        (Value::Object(a), Value::Object(b)) => {
            for (k, v) in b {
                merge(a.entry(k.clone()).or_insert(Value::Null), v);
            }
        }
        (a, b) => *a = b.clone(),
    }
}

/// H = W/R per bin from one time-domain passage over the multi-sine.
fn td_transfer(s: &Scenario, creep: CreepLaw, bins: &[usize]) -> Vec<Complex64> {
    td_transfer_with(s, creep, NonHertzian::Off, bins)
}

fn td_transfer_with(
    s: &Scenario,
    creep: CreepLaw,
    contact: NonHertzian,
    bins: &[usize],
) -> Vec<Complex64> {
    let mut p = TimeDomainPassage::with_options(s, creep, contact).expect("passage plans");
    let n = (s.spec().numerics.segment_length_m / s.spec().numerics.dx_m).round() as usize;
    let z = multisine(n, bins, 1e-6);
    let out = p.run(&[(Rail::Low, &z)]).expect("passage runs");
    println!("{:?}", out.stats);
    assert!(
        out.stats.max_newton_iterations < 30 && out.stats.contact_loss_steps == 0,
        "{:?}",
        out.stats
    );
    let w = &out.rails[0].1;
    bins.iter()
        .map(|&j| dft_bin(w, j) / dft_bin(&z, j))
        .collect()
}

/// Issue 5 step 3: at small amplitude (1 µm per component) the time-domain passage and
/// `LinearPassage::transfer` describe the same linearised physics, so H(1/λ) must agree at
/// the corrugation wavelengths 50 and 80 mm. Reference: the linear model (passage.rs) on
/// the same scenario. Measured (dt 2e-5 s, 16 × 16, main of 06:40 UTC with the s3-phys
/// linear model): online law 80 mm −0.5 dB / −0.04 rad, 50 mm +2.3 dB / +0.13 rad; online
/// non-Hertzian 80 mm +0.7 dB / +0.03 rad, 50 mm +3.5 dB / +0.01 rad. Tolerance: |H| within
/// 5 dB and arg H within 0.5 rad — the models differ in the track (finite, discretely
/// supported Timoshenko FE track vs the linear model's beam), in the other wheel (the time
/// domain keeps the high-rail contact, Hertz + creep + flange spring, on the same flexible
/// wheelset; the linear model sees one contact) and in the longitudinal/torsional dynamics
/// (time domain only). The creep law is not the cause: FASTSIM online gives the same H
/// within 0.5 dB (`transfer_comparison_table`), and the post-processed non-Hertzian wear
/// equals the online law's within 0.5 dB / 0.15 rad at 31–200 mm.
#[test]
fn small_amplitude_agrees_with_linear_model() {
    // 16 × 16: the online contact uses this grid (the linear H at 80 mm moved by 2 dB
    // between 12 × 12 and 16 × 16 before the s3-phys update).
    // Tolerance per model (measured on 756accb): the online law (Polach) is -3.3 dB at
    // 80 mm, within 5 dB. The online non-Hertzian passage was -4.0 dB at 80 mm; it became
    // -5.05 dB when the linear passage's full-sliding creep tangent changed from FASTSIM's
    // leading-edge stick zone to Kalker's exact theory (tests/growth_effects.rs
    // full_sliding_tangent_follows_the_exact_theory), which raised the linear |H| near
    // 104-110 Hz by about 1 dB. So its tolerance is 6 dB: the 4 dB gap at 80 mm between the
    // time-domain passages and the linear one is not absorbed here: tests/growth_td_linear_gap.rs
    // traces it to the lateral sleeper coupling (one rigid sleeper under both rails in the
    // time-domain track, independent lateral half sleepers in the linear default) and to the
    // Polach law's leftover slope at full sliding (−36 kN against the exact −0.54 kN).
    let s = reduced(json!({ "numerics": { "contact_grid_nx": 16, "contact_grid_ny": 16 } }));
    let lin = LinearPassage::new(&s, Rail::Low).expect("linear passage");
    let bins = [10usize, 16]; // 80 mm, 50 mm
    let h = td_transfer(&s, CreepLaw::Polach, &bins);
    let h_online = td_transfer_with(&s, CreepLaw::Polach, NonHertzian::Online, &bins);
    let models = [
        ("online law", 5.0),
        ("online law", 5.0),
        ("online non-Hertzian", 6.0),
        ("online non-Hertzian", 6.0),
    ];
    for ((j, ht), (model, tol_db)) in bins
        .iter()
        .cycle()
        .zip(h.iter().chain(&h_online))
        .zip(models)
    {
        let lambda = 0.8 / *j as f64;
        let hl = lin.transfer(1.0 / lambda);
        let db = 20.0 * (ht.norm() / hl.norm()).log10();
        let dphi = (ht / hl).arg();
        println!(
            "{model}: λ = {:.1} mm: time domain |H| {:.3e} arg {:+.2}; linear |H| {:.3e} arg {:+.2}",
            lambda * 1e3,
            ht.norm(),
            ht.arg(),
            hl.norm(),
            hl.arg()
        );
        assert!(
            db.abs() < tol_db && dphi.abs() < 0.5,
            "{model}, λ = {:.0} mm: |H| differs by {db:.2} dB (tol {tol_db} dB), arg by {dphi:.2} rad (tol 0.5)",
            lambda * 1e3
        );
    }
}

/// Diagnostic (run with `--ignored --nocapture`): H over 31–200 mm, time domain with Polach
/// and FASTSIM against the linear model.
#[test]
#[ignore]
fn transfer_comparison_table() {
    let s = reduced(json!({ "numerics": { "contact_grid_nx": 16, "contact_grid_ny": 16 } }));
    let lin = LinearPassage::new(&s, Rail::Low).expect("linear passage");
    let bins: Vec<usize> = (4..=26).step_by(2).collect();
    let hp = td_transfer(&s, CreepLaw::Polach, &bins);
    let hf = td_transfer(&s, CreepLaw::Fastsim, &bins);
    let hpp = td_transfer_with(&s, CreepLaw::Polach, NonHertzian::PostProcessed, &bins);
    let hon = td_transfer_with(&s, CreepLaw::Polach, NonHertzian::Online, &bins);
    for (k, &j) in bins.iter().enumerate() {
        let lambda = 0.8 / j as f64;
        let hl = lin.transfer(1.0 / lambda);
        println!(
            "λ {:6.1} mm f {:6.1} Hz | lin {:.3e} {:+.2} | td-polach {:.3e} {:+.2} | td-fastsim {:.3e} {:+.2} | td-post {:.3e} {:+.2} | td-online {:.3e} {:+.2}",
            lambda * 1e3,
            s.speed_m_s() / lambda,
            hl.norm(),
            hl.arg(),
            hp[k].norm(),
            hp[k].arg(),
            hf[k].norm(),
            hf[k].arg(),
            hpp[k].norm(),
            hpp[k].arg(),
            hon[k].norm(),
            hon[k].arg()
        );
    }
}

fn collect(s: &Scenario, resume: Option<GrowthState>) -> Vec<IterationRecord> {
    let mut obs = CollectingObserver::default();
    growth::run(s, resume, &mut obs).expect("time-domain run");
    obs.iterations
}

/// Issue 5 numerics: a run resumed from a stored iteration equals the uninterrupted one, bit
/// for bit — the resumed iteration re-runs the passage (post-processed non-Hertzian contact)
/// on the stored irregularity, so this is also the same-input, same-output check.
#[test]
fn time_domain_run_resumes_bit_identically() {
    let s = reduced(json!({ "max_wear_steps": 2 }));
    let a = collect(&s, None);
    assert_eq!(a.len(), 2);
    let rest = collect(&s, Some(a[0].state.clone()));
    assert_eq!(rest, a[1..].to_vec(), "resume after iteration 1");
    let r = &a[0].rails[0];
    assert!(
        r.wear.mean_depth_per_passage_m > 0.0 && r.wear.rms_irregular_per_passage_m > 0.0,
        "{:?}",
        r.wear
    );
}

/// 1/3-octave levels of the irregular wear of one passage over the scenario's initial
/// (ISO 3095) roughness.
fn wear_levels(s: &Scenario) -> Vec<f64> {
    let init = growth::initial_state(s).expect("initial state");
    let z = &init.rails[0].1;
    let mut p = TimeDomainPassage::new(s).expect("passage plans");
    let out = p.run(&[(Rail::Low, z)]).expect("passage runs");
    let w = &out.rails[0].1;
    let m = w.iter().sum::<f64>() / w.len() as f64;
    let w_irr: Vec<f64> = w.iter().map(|x| x - m).collect();
    SpectrumPlan::new(w.len(), init.dx_m).band_levels_db(&w_irr)
}

/// Issue 5 numerics: "halving the time step and the contact grid size changes the predicted
/// levels by less than 1 dB in the corrugation band" (4–14 cm). Checked where the levels are
/// made: the irregular wear of one passage (post-processed non-Hertzian contact) over the ISO
/// 3095 roughness, per 1/3-octave band — the roughness levels after N wear steps follow from
/// it. Reference: the same passage at half the time step (1e-5 s) and half the element size
/// (24 × 24 instead of 12 × 12); tolerance 1 dB per band.
#[test]
fn halving_time_step_and_grid_changes_wear_levels_below_1_db() {
    let a = reduced(json!({}));
    let b = reduced(json!({ "numerics": { "time_step_s": 1.0e-5,
                                          "contact_grid_nx": 24, "contact_grid_ny": 24 } }));
    let la = wear_levels(&a);
    let lb = wear_levels(&b);
    let axes = growth::output_axes(&a);
    let mut checked = 0;
    for (i, c) in axes.band_centres_m.iter().enumerate() {
        if *c >= 0.04 && *c <= 0.125 {
            let d = (la[i] - lb[i]).abs();
            println!("band {:.0} mm: {:.2} vs {:.2} dB", c * 1e3, la[i], lb[i]);
            assert!(
                d < 1.0,
                "band {:.0} mm: wear level {:.2} vs {:.2} dB (tol 1 dB)",
                c * 1e3,
                la[i],
                lb[i]
            );
            checked += 1;
        }
    }
    assert!(checked >= 5, "corrugation bands checked: {checked}");
}

fn field_errors(e: ScenarioError) -> Vec<String> {
    match e {
        ScenarioError::Invalid(v) => v.into_iter().map(|f| f.field).collect(),
        other => panic!("expected field errors, got {other}"),
    }
}

/// Bad numerics of the time-domain passage are typed errors naming the field.
#[test]
fn bad_time_domain_numerics_name_the_field() {
    let e = resolve(json!({ "numerics": { "passage_model": "time_domain", "time_step_s": 1.0 } }))
        .expect_err("time step out of range");
    assert!(field_errors(e).contains(&"numerics.time_step_s".to_string()));
    let e = resolve(json!({ "numerics": { "passage_model": "time_domain",
                                            "segment_length_m": 40.0 } }))
    .expect_err("segment longer than the track allows");
    assert!(field_errors(e).contains(&"numerics.segment_length_m".to_string()));
    let e = resolve(json!({ "numerics": { "passage_model": "time_domain" },
                            "vehicle": { "wheelset_model": "modal_list" } }))
    .expect_err("modal-list wheelset");
    assert!(field_errors(e).contains(&"numerics.passage_model".to_string()));
    let e = resolve(json!({ "numerics": { "passage_model": "time_domain",
                                            "contact_grid_nx": 2 } }))
    .expect_err("grid too coarse");
    assert!(field_errors(e).contains(&"numerics.contact_grid_nx".to_string()));
}

/// Run one reduced time-domain iteration with an observer that says Stop at the first
/// progress report from inside the passage whose fraction exceeds `above`; returns the
/// fractions it stopped at, after checking that the run ended Cancelled with nothing stored.
fn stop_inside_passage_above(above: f64) -> Vec<f64> {
    use corrugation::engine::growth::TerminationReason;
    use corrugation::engine::observer::{Control, Observer, Progress};
    struct StopAbove {
        above: f64,
        at: Vec<f64>,
        iterations: usize,
    }
    impl Observer for StopAbove {
        fn on_progress(&mut self, p: &Progress) -> Control {
            if p.stage == "passage" && p.fraction_of_iteration > self.above {
                self.at.push(p.fraction_of_iteration);
                return Control::Stop;
            }
            Control::Continue
        }
        fn on_iteration(&mut self, _: &IterationRecord) -> Control {
            self.iterations += 1;
            Control::Continue
        }
    }
    let s = reduced(json!({ "max_wear_steps": 1 }));
    let mut obs = StopAbove {
        above,
        at: Vec::new(),
        iterations: 0,
    };
    let out = growth::run(&s, None, &mut obs).expect("cancelled run is not an error");
    assert_eq!(out.termination, TerminationReason::Cancelled);
    assert_eq!((out.iterations, obs.iterations), (0, 0), "nothing stored");
    obs.at
}

/// A cancel request reaches a running passage (not only the gaps between passages): an
/// observer that says Stop at the first progress report from inside the passage (a
/// fraction above zero) ends the run as Cancelled with no iteration stored. A fine-grid
/// passage takes minutes, so a job must not wait for it to finish.
#[test]
fn cancel_stops_a_running_passage() {
    let at = stop_inside_passage_above(0.0);
    assert_eq!(at.len(), 1, "stopped at the first report inside");
    assert!(
        at[0] > 0.0 && at[0] < 0.8,
        "the report came from inside the passage: fraction {}",
        at[0]
    );
}

/// Irregular-wear 1/3-octave levels of one passage with chosen contact controls, and the
/// passage's output.
fn wear_levels_with(
    s: &Scenario,
    opts: PostOptions,
) -> (Vec<f64>, corrugation::engine::passage::PassageWear) {
    let init = growth::initial_state(s).expect("initial state");
    let z: Vec<(Rail, &[f64])> = init.rails.iter().map(|(r, z)| (*r, &z[..])).collect();
    let mut p =
        TimeDomainPassage::with_post_options(s, CreepLaw::Polach, NonHertzian::PostProcessed, opts)
            .expect("passage plans");
    let out = p.run(&z).expect("passage runs");
    let w = &out.rails[0].1;
    let m = w.iter().sum::<f64>() / w.len() as f64;
    let w_irr: Vec<f64> = w.iter().map(|x| x - m).collect();
    (
        SpectrumPlan::new(w.len(), init.dx_m).band_levels_db(&w_irr),
        out,
    )
}

/// Issue 5 step 2: the post-processing shares its chunks among two threads; the result must
/// not depend on the number of threads, bit for bit (wear of both rails, the online law's
/// wear and every counter). Both rails evaluated, so two contacts × four chunks are shared.
#[test]
fn post_processing_on_two_threads_is_bit_identical_to_one() {
    let s = reduced(json!({ "evaluate": { "rails": ["low", "high"] } }));
    let one = PostOptions {
        threads: 1,
        ..PostOptions::default()
    };
    let two = PostOptions {
        threads: 2,
        ..PostOptions::default()
    };
    let (_, a) = wear_levels_with(&s, one);
    let (_, b) = wear_levels_with(&s, two);
    assert_eq!(a.rails.len(), 2);
    assert_eq!(a, b, "one thread vs two threads");
}

/// Issue 5 step 1: the fast settings of the non-Hertzian contact ([`PostOptions::default`]:
/// tangential tolerance 3e-3, normal 1e-6, k = ⌊nx/7.8⌋ elements per evaluation, the rail in
/// four chunks) against the former exact path ([`PostOptions::reference`]: 1e-4, 1e-7, one
/// element, one chunk) on the reduced scenario at 16 × 16 (k = 2), per shortcut and all
/// together: the 1/3-octave levels of one passage's irregular wear in the 4–12.5 cm bands.
/// Stated costs (tolerances; measured 13 Dec 2026 in brackets): tolerances < 0.1 dB
/// (0.0002), k = 2 < 0.3 dB (0.040), chunks < 0.05 dB (0.0000), all < 0.3 dB (0.040); and
/// what the criterion k·Δx ≤ a0/3 avoids: k = 3 < 0.3 dB (0.25), k = 4 < 0.5 dB (0.38) —
/// all inside the 1 dB of the numerics finding.
#[test]
fn fast_contact_settings_cost_below_stated_errors() {
    let s = reduced(json!({ "numerics": { "contact_grid_nx": 16, "contact_grid_ny": 16 } }));
    let reference = PostOptions::reference();
    let (lr, _) = wear_levels_with(&s, reference);
    let axes = growth::output_axes(&s);
    let cases = [
        (
            "tolerances 3e-3 / 1e-6",
            PostOptions {
                tangential_tolerance: 3e-3,
                normal_tolerance: 1e-6,
                ..reference
            },
            0.1,
        ),
        (
            "k = 2 elements per evaluation",
            PostOptions {
                step_elements: Some(2),
                ..reference
            },
            0.3,
        ),
        (
            "four chunks",
            PostOptions {
                chunks_per_site: 4,
                ..reference
            },
            0.05,
        ),
        (
            "k = 3 elements per evaluation",
            PostOptions {
                step_elements: Some(3),
                ..reference
            },
            0.3,
        ),
        (
            "k = 4 elements per evaluation",
            PostOptions {
                step_elements: Some(4),
                ..reference
            },
            0.5,
        ),
        (
            "Jacobi-preconditioned tangential CG",
            PostOptions {
                tangential_jacobi: true,
                ..reference
            },
            0.01,
        ),
        ("all (default)", PostOptions::default(), 0.3),
    ];
    for (name, opts, tol) in cases {
        let (l, _) = wear_levels_with(&s, opts);
        let mut dmax: f64 = 0.0;
        for (i, c) in axes.band_centres_m.iter().enumerate() {
            if *c >= 0.04 && *c <= 0.125 {
                dmax = dmax.max((l[i] - lr[i]).abs());
            }
        }
        println!("{name}: max level change {dmax:.4} dB in 4-12.5 cm");
        assert!(
            dmax < tol,
            "{name}: wear levels change by {dmax:.3} dB against the reference (tol {tol} dB)"
        );
    }
}

/// The grinding-interval preset with the time-domain passage resolves with the settings its
/// doc states (time-domain passage, low rail, 2 m, 16 × 16, the year's iteration plan).
#[test]
fn year_time_domain_preset_resolves() {
    let s = scenario::resolve(&ScenarioRequest {
        preset: Some("stockholm-r120-year-td".into()),
        overrides: None,
        outputs: None,
    })
    .expect("stockholm-r120-year-td resolves");
    let n = &s.spec().numerics;
    assert_eq!(n.passage_model, "time_domain");
    assert_eq!((n.contact_grid_nx, n.contact_grid_ny), (16, 16));
    assert!((n.segment_length_m - 2.0).abs() < 1e-12);
    assert_eq!(s.rails(), vec![Rail::Low]);
    assert_eq!(s.spec().iterations.days, Some(365.0));
}

/// A cancel request also reaches the threaded post-processing: an observer that says Stop
/// at the first report from the non-Hertzian post-processing (passage fraction above ½,
/// reported as 0.8 × fraction > 0.4) ends the run as Cancelled with nothing stored, the
/// report coming from inside the post-processing (fraction in (0.4, 0.8]; the workers beside
/// the time loop may have done all of it by the first report after the loop).
#[test]
fn cancel_stops_the_threaded_post_processing() {
    let at = stop_inside_passage_above(0.4);
    assert_eq!(
        at.len(),
        1,
        "stopped at the first report from the post-processing"
    );
    assert!(
        at[0] > 0.4 && at[0] <= 0.8,
        "the report came from the post-processing: fraction {}",
        at[0]
    );
}

/// Issue 5 speed: the chord steps of the implicit contact update (the last Newton Jacobian
/// reused while it contracts, `TimeDomainPassage::set_jacobian_reuse`) against a new
/// Jacobian in every iteration (the former path). Both stop on the same force tolerance
/// (1e-9 of the wheel load), so the wear of one passage over the ISO 3095 roughness must
/// agree to round-off of that tolerance: the online law's wear per sample within 1e-6 of its
/// largest value, and the post-processed levels in the 4–12.5 cm bands within 0.001 dB
/// (measured 13 Dec 2026: see the printed figures). The chord steps must actually be taken
/// (most iterations) — else the test compares a path with itself.
#[test]
fn chord_newton_matches_full_newton() {
    let s = reduced(json!({}));
    let init = growth::initial_state(&s).expect("initial state");
    let z: Vec<(Rail, &[f64])> = init.rails.iter().map(|(r, z)| (*r, &z[..])).collect();
    let run = |reuse: bool| {
        let mut p = TimeDomainPassage::new(&s).expect("passage plans");
        p.set_jacobian_reuse(reuse);
        p.run(&z).expect("passage runs")
    };
    let chord = run(true);
    let full = run(false);
    assert_eq!(
        full.stats.chord_iterations, 0,
        "full Newton takes no chord step"
    );
    assert!(
        chord.stats.chord_iterations * 2 > chord.stats.newton_iterations,
        "chord steps {} of {} iterations",
        chord.stats.chord_iterations,
        chord.stats.newton_iterations
    );
    let levels = |w: &[f64]| {
        let m = w.iter().sum::<f64>() / w.len() as f64;
        let w_irr: Vec<f64> = w.iter().map(|x| x - m).collect();
        SpectrumPlan::new(w.len(), init.dx_m).band_levels_db(&w_irr)
    };
    let (wa, wb) = (&chord.online_rails[0].1, &full.online_rails[0].1);
    let scale = wb.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let dmax = wa
        .iter()
        .zip(wb)
        .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
    let (la, lb) = (levels(&chord.rails[0].1), levels(&full.rails[0].1));
    let axes = growth::output_axes(&s);
    let mut lmax: f64 = 0.0;
    for (i, c) in axes.band_centres_m.iter().enumerate() {
        if *c >= 0.04 && *c <= 0.125 {
            lmax = lmax.max((la[i] - lb[i]).abs());
        }
    }
    println!(
        "chord vs full Newton: online wear {:.2e} of max, post-processed levels {lmax:.2e} dB; \
         iterations {} ({} chord) vs {}",
        dmax / scale,
        chord.stats.newton_iterations,
        chord.stats.chord_iterations,
        full.stats.newton_iterations
    );
    assert!(
        dmax <= 1e-6 * scale,
        "online wear differs by {dmax:e} of {scale:e} (tol 1e-6 relative)"
    );
    assert!(
        lmax < 1e-3,
        "post-processed levels differ by {lmax:e} dB (tol 0.001 dB)"
    );
}

/// Issue 5 speed: the Jacobi preconditioner of the tangential active-set CG
/// (`PostOptions::tangential_jacobi`, on by default) against the unpreconditioned CG at the
/// fast defaults otherwise (tolerance 3e-3 of µN): both stop on the same KKT residual, so
/// the levels of one passage's irregular wear in the 4–12.5 cm bands agree within what that
/// tolerance allows (stated 0.05 dB; measured 13 Dec 2026: printed), and the preconditioned
/// path takes fewer FFT products (the point of it).
#[test]
fn jacobi_preconditioner_costs_below_stated_error() {
    let s = reduced(json!({ "numerics": { "contact_grid_nx": 16, "contact_grid_ny": 16 } }));
    let plain = PostOptions {
        tangential_jacobi: false,
        ..PostOptions::default()
    };
    let (lp, op) = wear_levels_with(&s, plain);
    let (lj, oj) = wear_levels_with(&s, PostOptions::default());
    let axes = growth::output_axes(&s);
    let mut dmax: f64 = 0.0;
    for (i, c) in axes.band_centres_m.iter().enumerate() {
        if *c >= 0.04 && *c <= 0.125 {
            dmax = dmax.max((lj[i] - lp[i]).abs());
        }
    }
    let per = |o: &corrugation::engine::passage::PassageWear| {
        o.stats.tangential_iterations as f64 / o.stats.contact_steps.max(1) as f64
    };
    println!(
        "Jacobi vs plain tangential CG: max level change {dmax:.4} dB in 4-12.5 cm; FFT \
         products per step {:.1} vs {:.1}",
        per(&oj),
        per(&op)
    );
    assert!(
        dmax < 0.05,
        "Jacobi preconditioner: levels change by {dmax:.4} dB (tol 0.05 dB)"
    );
    assert!(
        per(&oj) < per(&op),
        "preconditioned {:.1} vs plain {:.1} products per step",
        per(&oj),
        per(&op)
    );
}
