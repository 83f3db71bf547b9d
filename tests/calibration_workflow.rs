//! Must-show tests of issue 7 (CALIBRATION.md §6) at CI size, on the fast surrogate. The
//! full-seed statistics are `#[ignore]`d tests (run with `cargo test --test
//! calibration_workflow -- --ignored`) and `corrugation calibrate --selftest`.

use corrugation::calibration::{
    CalibrationOptions, Campaign, EffectId, MeasuredSeriesSet, calibrate,
    data_only::{DataOnlyOptions, SeriesData, analyse},
    generate::{GenerateSpec, HiddenEffect, MDE_FACTOR, Strength, generate},
    selftest::{Scenario, run_scenario, run_trial},
    surrogate::{BaseParams, Extras},
};

/// CI-size options: B = 199 (smallest B with p resolution below α = 0.01).
fn ci_opts() -> CalibrationOptions {
    CalibrationOptions {
        bootstrap_replicates: 199,
        stability_resamples: 50,
        spot_checks: 0,
        ..Default::default()
    }
}

fn hidden(e: EffectId, strength: f64) -> HiddenEffect {
    HiddenEffect {
        effect: e,
        value: None,
        strength_mde: Some(strength),
        onset_day: None,
    }
}

/// CALIBRATION.md §6.2 T2 at the §6.4 CI size R = 200 (B = 199), base parameters redrawn
/// from their priors per seed, split in two halves of 100 seeds so that the test harness runs
/// them in parallel: an effect is named in at most 2 % of seeds (issue 7) in each half, i.e.
/// ≤ 2 of 100. (A 95 % upper binomial bound ≤ 0.02 would need ~500 seeds, §6.3; at 0/200
/// the one-sided Clopper–Pearson bound is 0.015.)
fn null_control(seeds: std::ops::Range<u64>) {
    let st = run_scenario(&Scenario::null(), seeds.clone(), &ci_opts()).expect("runs");
    eprintln!(
        "T2 null seeds {seeds:?}: named in {}/{} seeds, verdicts {:?}",
        st.wrong, st.runs, st.verdicts
    );
    assert!(
        st.wrong * 50 <= st.runs,
        "null control named an effect in {} of {} seeds (allowed ≤ 2 %): {:?}",
        st.wrong,
        st.runs,
        st.verdicts
    );
}

#[test]
fn null_control_false_positive_rate_within_bound() {
    null_control(0..100);
}

#[test]
fn null_control_false_positive_rate_within_bound_second_half() {
    null_control(100..200);
}

#[test]
fn absorbed_effect_is_flagged_not_identifiable_and_not_named() {
    // CALIBRATION.md §6.2 T6 / §5.6 item 1: with only two measurement days (0 and 469) a wear
    // regime change (log k2/k1 = 0.8 from day 200) is just another growth-rate factor, which
    // the wear coefficient mimics. Expected: its absorption ratio ‖P·B‖/‖B‖ < 0.2 on every
    // screened column, so it is reported "not identifiable" (identifiable = false), and no
    // effect is attributed (4 seeds).
    for seed in 0..4 {
        let mut spec = GenerateSpec::new("T6 absorbed regime", 6000 + seed);
        spec.days = vec![0.0, 469.0];
        spec.hidden = vec![HiddenEffect {
            effect: EffectId::WearRegime,
            value: Some(0.8),
            strength_mde: None,
            onset_day: Some(200.0),
        }];
        let (t, rep, _) = run_trial(&spec, &ci_opts()).expect("runs");
        let rows: Vec<_> = rep
            .screening
            .iter()
            .filter(|r| r.effect == "wear_regimes")
            .collect();
        assert!(!rows.is_empty(), "seed {seed}: wear_regimes not screened");
        for r in &rows {
            assert!(
                r.absorption_ratio < 0.2 && !r.identifiable,
                "seed {seed}: step {} absorption ratio {:.3} (need < 0.2, flagged)",
                r.step,
                r.absorption_ratio
            );
        }
        eprintln!(
            "T6 seed {seed}: absorption ratio {:.3}, identifiable {}, verdict {} {:?}",
            rows[0].absorption_ratio, rows[0].identifiable, t.verdict, t.named
        );
        assert!(
            t.named.is_empty(),
            "seed {seed}: an absorbed effect must not lead to an attribution: {:?}",
            t.named
        );
    }
}

#[test]
fn misset_wear_coefficient_is_not_blamed_on_an_effect() {
    // CALIBRATION.md §6.2 T2b: truth differs only in the wear coefficient (×2) or friction
    // (×0.7); base recalibration must absorb it, no effect may be named (0 of 20 seeds each).
    for (id, base) in [
        (
            "wear x2",
            BaseParams {
                ln_wear: 2f64.ln(),
                ln_friction: 0.0,
                ln_traffic: 0.0,
            },
        ),
        (
            "friction x0.7",
            BaseParams {
                ln_wear: 0.0,
                ln_friction: 0.7f64.ln(),
                ln_traffic: 0.0,
            },
        ),
    ] {
        let mut sc = Scenario::null();
        sc.id = id.into();
        sc.base = Some(base);
        let st = run_scenario(&sc, 0..20, &ci_opts()).expect("runs");
        eprintln!(
            "T2b {id}: blamed on an effect in {}/{} seeds, verdicts {:?}",
            st.wrong, st.runs, st.verdicts
        );
        assert_eq!(
            st.wrong, 0,
            "{id}: an effect was blamed in {} of {} seeds: {:?}",
            st.wrong, st.runs, st.verdicts
        );
    }
}

#[test]
fn hidden_saturation_detected_after_day_300_and_gap_shrinks() {
    // CALIBRATION.md §6.5: a Stockholm-like campaign with amplitude saturation (plastic flow)
    // hidden, on the surrogate (the real-engine version is tests/calibration_engine.rs).
    // Strength: 4 × the *linear* MDE (a strong saturation by the tangent; as recoverable
    // signal it is ~1.5–2 MDE, which is below "medium" — see tests/calibration_t1.rs, where
    // plastic flow at medium strength cannot be reached within its plausible range).
    // Asserted: plastic_flow named top-1 in ≥ 3 of 5 seeds, never a wrong first name, and the
    // gap table's held-out RMS decreases at the accepted step (T11).
    let mut named = 0;
    for seed in 0..5 {
        let mut spec = GenerateSpec::new("stockholm-like saturation", 2000 + seed);
        spec.hidden = vec![hidden(EffectId::PlasticFlow, 4.0)];
        spec.strength = Strength::LinearMde;
        let (t, rep, _) = run_trial(&spec, &ci_opts()).expect("runs");
        if t.named.first().map(String::as_str) == Some("plastic_flow") {
            named += 1;
            let h: Vec<f64> = rep
                .gap_table
                .iter()
                .filter_map(|g| g.holdout_rms_db)
                .collect();
            assert!(
                h.windows(2).all(|w| w[1] < w[0]),
                "held-out RMS must decrease at each accepted step: {h:?}"
            );
        }
        assert!(
            t.named.first().is_none_or(|n| n == "plastic_flow"),
            "seed {seed}: wrong effect named first {:?}",
            t.named
        );
    }
    assert!(
        named >= 3,
        "plastic_flow named in {named}/5 seeds (need ≥ 3)"
    );
}

#[test]
fn two_hidden_effects_recovered_in_any_order() {
    // CALIBRATION.md §6.2 T4, separable pair (discrete support + trailing wheelset: pinned-pinned
    // band vs the 5/8 cm peak ratio), each strength solved alone as k × the secant
    // orthogonalised MDE. Both orders of the forward selection: (discrete 4, trailing 3) and
    // (discrete 2, trailing 4) — the stronger one tends to be added first (discrete support
    // carries more signal per MDE step, so the second case needs a weaker discrete support
    // for trailing wheelset to be picked first in some seed). Asserted per
    // order: both named in ≥ 3 of 4 seeds and never a third (spurious) effect (§6.2 T4
    // "set-level exact recovery; order-independence; no third spurious effect"); over both
    // orders, each effect is named first at least once (the selection really ran in both
    // orders).
    let pair = [EffectId::DiscreteSupport, EffectId::TrailingWheelset];
    let mut first = Vec::new();
    for strengths in [[4.0, 3.0], [2.0, 4.0]] {
        let mut both = 0;
        let mut lines = Vec::new();
        for seed in 0..4 {
            let mut spec = GenerateSpec::new("pair", 3000 + seed);
            spec.hidden = vec![hidden(pair[0], strengths[0]), hidden(pair[1], strengths[1])];
            let (t, _, _) = run_trial(&spec, &ci_opts()).expect("runs");
            assert!(
                t.named
                    .iter()
                    .all(|n| pair.iter().any(|e| e.name() == n.as_str())),
                "strengths {strengths:?} seed {seed}: spurious effect in {:?}",
                t.named
            );
            both += (t.named.len() == 2) as usize;
            first.extend(t.named.first().cloned());
            lines.push(format!("seed {seed}: {} {:?}", t.verdict, t.named));
        }
        eprintln!("T4 separable strengths {strengths:?}: both named in {both}/4: {lines:?}");
        assert!(
            both >= 3,
            "strengths {strengths:?}: both effects recovered in {both}/4 seeds (need ≥ 3): {lines:?}"
        );
    }
    for e in pair {
        assert!(
            first.iter().any(|n| n == e.name()),
            "{} was never selected first: {first:?}",
            e.name()
        );
    }
}

#[test]
fn collinear_pair_gives_no_wrong_name() {
    // CALIBRATION.md §6.2 T4, collinear pair: traffic speed spread + lateral wander (both
    // reduce and smear the growth peaks; step-1 |cos| of their orthogonalised signatures
    // measured 0.87–0.97), each at medium strength solved alone, 10 seeds (20 in
    // `corrugation calibrate --selftest --only collinear`). Expected by §6.2: AMBIGUOUS or one
    // of the pair plus PARTIALLY_EXPLAINED; by the §5.6 item 9 rules EXPLAINED{one of the pair}
    // is also correct when one refit beats the other by Δ(2 log L) ≥ 2 and closes the gap.
    // Asserted: never a name outside the pair (§6.3 wrong attribution) and one of the pair
    // named in ≥ 5 of 10 seeds (measured 7/10: EXPLAINED{one} 6, AMBIGUOUS 1; UNEXPLAINED 3).
    // With the former 9-node Gauss–Hermite speed quadrature the
    // numerical gate fired in ~4/10 (measured 6/10 named); the converged 25-node rule
    // (surrogate.rs `normal_midpoint_rule`) removed that.
    let pair = [EffectId::SpeedSpread, EffectId::ContactPointShift];
    let mut named = 0;
    let mut lines = Vec::new();
    for seed in 0..10u64 {
        let mut spec = GenerateSpec::new("collinear pair", 1000 + seed);
        spec.hidden = pair.iter().map(|&e| hidden(e, 3.0)).collect();
        let mut o = ci_opts();
        o.seed = o.seed.wrapping_add(seed);
        let (t, _, _) = run_trial(&spec, &o).expect("runs");
        lines.push(format!("seed {seed}: {} {:?}", t.verdict, t.named));
        assert!(
            t.named
                .iter()
                .all(|n| pair.iter().any(|e| e.name() == n.as_str())),
            "seed {seed}: a name outside the collinear pair: {} {:?}",
            t.verdict,
            t.named
        );
        named += (!t.named.is_empty()) as usize;
    }
    eprintln!("T4 collinear: one of the pair named in {named}/10: {lines:?}");
    assert!(
        named >= 5,
        "one of the collinear pair named in {named}/10 (need ≥ 5): {lines:?}"
    );
}

#[test]
fn leave_one_effect_out_returns_unexplained_and_lists_true_effect_as_nearest() {
    // CALIBRATION.md §6.2 T5 leave-one-out for 3 effects (§6.4): hide X at medium strength
    // (3 × secant orthogonalised MDE), remove X from the library, 10 seeds each (R = 20 in
    // `corrugation calibrate --selftest --only leave-one-out`). Asserted: verdicts are
    // UNEXPLAINED, PARTIALLY_EXPLAINED or NO_DISCREPANCY (never EXPLAINED/AMBIGUOUS by a wrong
    // name alone); a wrong name in ≤ 10 % of all runs (§6.3, T5 ≤ 0.10); and whenever the
    // verdict is UNEXPLAINED the true effect is listed among the top-3 nearest library
    // signatures (cosine computed with the full library, §5.6 item 9) in ≥ 90 % of those runs.
    let mut wrong = 0;
    let mut runs = 0;
    let (mut unexplained, mut listed) = (0, 0);
    let mut lines = Vec::new();
    for e in [
        EffectId::DiscreteSupport,
        EffectId::SpeedSpread,
        EffectId::TrailingWheelset,
    ] {
        let mut sc = Scenario::single(e, 3.0);
        sc.id = format!("T5 leave-one-out {}", e.name());
        sc.library.retain(|&l| l != e);
        sc.expect = vec![];
        let st = run_scenario(&sc, 0..10, &ci_opts()).expect("runs");
        wrong += st.wrong;
        runs += st.runs;
        for t in &st.trials {
            assert!(
                matches!(
                    t.verdict.as_str(),
                    "UNEXPLAINED" | "PARTIALLY_EXPLAINED" | "NO_DISCREPANCY"
                ),
                "{}: verdict {} {:?}",
                sc.id,
                t.verdict,
                t.named
            );
            if t.verdict == "UNEXPLAINED" {
                unexplained += 1;
                listed += t.nearest.iter().any(|n| n == e.name()) as usize;
            }
        }
        let l = format!(
            "{}: wrong {}/{}, verdicts {:?}, nearest {:?}",
            sc.id,
            st.wrong,
            st.runs,
            st.verdicts,
            st.trials
                .iter()
                .map(|t| t.nearest.clone())
                .collect::<Vec<_>>()
        );
        eprintln!("{l}");
        lines.push(l);
    }
    assert!(
        wrong * 10 <= runs,
        "wrong names in {wrong}/{runs} (≤ 10 %): {lines:#?}"
    );
    assert!(
        unexplained > 0 && listed * 10 >= unexplained * 9,
        "true effect among the nearest 3 in {listed}/{unexplained} UNEXPLAINED runs (≥ 90 %): {lines:#?}"
    );
}

#[test]
fn out_of_library_mechanism_is_not_given_a_wrong_name() {
    // CALIBRATION.md §6.2 T5: a longitudinal-mode mechanism (extra 350 Hz resonance, not in the
    // library) → UNEXPLAINED or PARTIALLY_EXPLAINED, never a wrong name alone (4 seeds).
    let mut sc = Scenario::null();
    sc.id = "longitudinal mode".into();
    sc.extras = Extras {
        seasonal_amplitude: 0.0,
        longitudinal_mode_weight: 0.6,
    };
    let st = run_scenario(&sc, 0..4, &ci_opts()).expect("runs");
    assert_eq!(
        st.wrong, 0,
        "named an effect for an out-of-library mechanism: {:?}",
        st.verdicts
    );
    assert!(
        st.verdicts
            .iter()
            .all(|v| v.0 == "UNEXPLAINED" || v.0 == "PARTIALLY_EXPLAINED"),
        "verdicts {:?}",
        st.verdicts
    );
}

#[test]
fn coarse_wear_block_triggers_numerical_gate() {
    // CALIBRATION.md §6.2 T9: truth = baseline; fitting surrogate with a too-coarse wear block
    // (block fraction 1.0 instead of 0.02) → NUMERICAL_SENSITIVITY, no physics attributed.
    let (c, _) = generate(&GenerateSpec::new("coarse", 5)).expect("generate");
    let mut o = ci_opts();
    o.numerics.max_block_fraction = 1.0;
    let rep = calibrate(&c, &o, &mut |_| true).expect("calibrate");
    eprintln!(
        "T9: verdict {}, max |ΔL|/σ {:.2} (threshold {})",
        rep.verdict.label(),
        rep.audit.numerical_gate.max_delta_over_sigma,
        rep.audit.numerical_gate.threshold
    );
    assert_eq!(
        rep.verdict.label(),
        "NUMERICAL_SENSITIVITY",
        "gate: {:?}",
        rep.audit.numerical_gate
    );
    assert!(rep.verdict.named_effects().is_empty());
}

#[test]
fn report_snapshot_is_deterministic() {
    // CALIBRATION.md §6.2 T12: same inputs and seed → byte-identical report.json.
    let mut spec = GenerateSpec::new("determinism", 9);
    spec.hidden = vec![hidden(EffectId::TrailingWheelset, 3.0)];
    let (c, _) = generate(&spec).expect("generate");
    let text = serde_json::to_string(&c.to_wire()).expect("wire");
    let run = || {
        let c = Campaign::from_json_str(&text).expect("parse");
        serde_json::to_string(&calibrate(&c, &ci_opts(), &mut |_| true).expect("calibrate"))
            .expect("json")
    };
    let (a, b) = (run(), run());
    eprintln!(
        "T12: two runs give {} and {} bytes of report.json, identical: {}",
        a.len(),
        b.len(),
        a == b
    );
    assert!(
        a == b,
        "report.json differs between identical runs of the same campaign text"
    );
    let mut o = ci_opts();
    o.seed += 1;
    let c = Campaign::from_json_str(&text).expect("parse");
    let other =
        serde_json::to_string(&calibrate(&c, &o, &mut |_| true).expect("calibrate")).expect("json");
    assert!(
        other != a,
        "a different seed must change the report (the seed is stored in the audit)"
    );
}

#[test]
fn cancellation_is_an_error_not_a_hang() {
    let (c, _) = generate(&GenerateSpec::new("cancel", 1)).expect("generate");
    let mut calls = 0;
    let r = calibrate(&c, &ci_opts(), &mut |_| {
        calls += 1;
        calls < 3
    });
    assert!(
        matches!(
            r,
            Err(corrugation::calibration::CalibrationError::Cancelled)
        ),
        "expected Cancelled, got {:?}",
        r.map(|r| r.verdict)
    );
}

#[test]
fn report_renders_markdown_and_svg() {
    let mut spec = GenerateSpec::new("render", 3);
    spec.hidden = vec![hidden(EffectId::DiscreteSupport, 4.0)];
    let (c, _) = generate(&spec).expect("generate");
    let rep = calibrate(&c, &ci_opts(), &mut |_| true).expect("calibrate");
    let md = rep.to_markdown();
    for section in [
        "**Verdict:",
        "## Gap table",
        "## Evidence",
        "## Screening",
        "## Audit",
    ] {
        assert!(md.contains(section), "markdown lacks {section}");
    }
    let figs = rep.figures_svg();
    for name in [
        "residual_heatmap.svg",
        "spectra_overlay.svg",
        "growth_curves.svg",
    ] {
        let svg = figs
            .iter()
            .find(|f| f.0 == name)
            .unwrap_or_else(|| panic!("missing {name}"));
        assert!(
            svg.1.starts_with("<svg") && svg.1.trim_end().ends_with("</svg>"),
            "{name} is not an SVG document"
        );
    }
}

fn niederwangen() -> MeasuredSeriesSet {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/reference/measured/niederwangen-sbb.json"
    );
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    MeasuredSeriesSet::from_json_str(&text).expect("valid series set")
}

#[test]
fn niederwangen_data_only_findings_are_plausible() {
    // Issue 7 must-show on real data (reference/measured/niederwangen-sbb.json, notes: grinding
    // marks near 1.6–2 cm fading slowly): the data-only analysis finds a spectral peak within
    // 12.5–25 mm that fades (excess on the last day smaller than on the first), falling trends
    // at 15.8 and 20 mm, most other bands roughly constant (≥ 12 of 25 flat), and names no
    // physical effect.
    let rep = analyse(
        &SeriesData::from_set(&niederwangen()),
        &DataOnlyOptions::default(),
    );
    for p in &rep.spectral_peaks {
        eprintln!(
            "Niederwangen peak {:.1} mm: excess {:+.1} dB (first day) → {:+.1} dB (last day)",
            1e3 * p.band_m,
            p.excess_first_day_db,
            p.excess_last_day_db
        );
    }
    for b in &rep.bands {
        eprintln!(
            "Niederwangen band {:.1} mm: {:+.2} ± {:.2} dB/yr ({})",
            1e3 * b.band_m,
            b.slope_db_per_year,
            b.slope_se_db_per_year,
            b.trend
        );
    }
    assert!(
        rep.named_effects.is_empty(),
        "no scenario: no effect may be named"
    );
    assert!(
        !rep.spectral_peaks.is_empty(),
        "no spectral peak found; findings {:?}",
        rep.findings
    );
    for p in &rep.spectral_peaks {
        assert!(
            (0.0125..=0.025).contains(&p.band_m),
            "peak at {} m outside 12.5–25 mm",
            p.band_m
        );
    }
    let e0: f64 = rep
        .spectral_peaks
        .iter()
        .map(|p| p.excess_first_day_db)
        .sum();
    let e1: f64 = rep
        .spectral_peaks
        .iter()
        .map(|p| p.excess_last_day_db)
        .sum();
    assert!(
        e1 < e0,
        "the grinding pattern should fade: excess {e0:.1} → {e1:.1} dB"
    );
    for lam in [0.019953, 0.015849] {
        let b = rep
            .bands
            .iter()
            .find(|b| (b.band_m - lam).abs() < 1e-6)
            .expect("band");
        assert_eq!(
            b.trend, "falling",
            "band {lam} m: {:+.2} ± {:.2} dB/yr",
            b.slope_db_per_year, b.slope_se_db_per_year
        );
    }
    let flat = rep.bands.iter().filter(|b| b.trend == "flat").count();
    assert!(
        flat >= 12,
        "only {flat} of 25 bands flat; findings {:?}",
        rep.findings
    );
    assert!(
        rep.findings
            .iter()
            .any(|f| f.contains("no physical effect is named"))
    );
}

#[test]
fn campaign_without_scenario_names_no_effect() {
    // Issue 7: with no scenario given, no physical effect is named (data-only verdict).
    let set = niederwangen();
    let s = &set.series[0];
    let wire = serde_json::json!({
        "name": "Niederwangen B2-L",
        "band_centres_m": set.band_centres_m,
        "measurements": s.measurements.iter().map(|m| serde_json::json!({
            "day": m.day, "levels_db": m.levels_db,
            "uncertainty_db": m.levels_db.iter().map(|v| v.map(|_| 1.5)).collect::<Vec<_>>()
        })).collect::<Vec<_>>()
    });
    let c = Campaign::from_json_str(&wire.to_string()).expect("campaign");
    let rep = calibrate(&c, &ci_opts(), &mut |_| true).expect("calibrate");
    assert!(
        rep.verdict.named_effects().is_empty(),
        "named {:?}",
        rep.verdict
    );
    assert!(rep.data_only.is_some(), "data-only analysis must run");
}

#[test]
fn medium_strength_means_the_signal_the_data_carry() {
    // Diagnosis of the T1 misses (issue 7): "3 × linear MDE" (CALIBRATION.md §5.6 item 4, a
    // tangent at the null) is not 3 MDE of recoverable signal for saturating effects.
    // Reference: GeneratedTruth::truth_signal_norm = sqrt(χ²) of the base-only refit of the
    // noise-free truth, in units of z_0.99 + z_0.8.
    // (1) Linear limit: for the near-linear discrete_support the refit-signal strength hits its
    //     target (3.00 ± 0.05 MDE) and the linear strength is within ±20 % of it.
    // (2) The saturating contact filter at 3 × linear MDE carries < 2 MDE in each of 3 seeds
    //     (measured median 1.1 over 20 seeds). 1.1 MDE is a noncentrality of 3.5: a single
    //     one-sided α = 0.01 test has power Φ(3.5 − 2.33) ≈ 0.88 at best, and with the
    //     family of 10 effects (critical z ≈ 3.1) Φ(0.4) ≈ 0.66 — so ≥ 90 % top-1 is out of
    //     reach for any method at this strength; the T1 rate must be read with the signal.
    let signal = |e: EffectId, strength: Strength, seed: u64| {
        let mut spec = GenerateSpec::new("signal", 1000 + seed);
        spec.hidden = vec![hidden(e, 3.0)];
        spec.strength = strength;
        let (_, truth) = generate(&spec).expect("generate");
        truth.truth_signal_norm.expect("signal norm") / MDE_FACTOR
    };
    for seed in 0..2 {
        let r = signal(EffectId::DiscreteSupport, Strength::RefitSignal, seed);
        let l = signal(EffectId::DiscreteSupport, Strength::LinearMde, seed);
        assert!(
            (r - 3.0).abs() < 0.05 && (l / r - 1.0).abs() < 0.2,
            "seed {seed}: discrete_support refit-strength signal {r:.3} MDE (want 3 ± 0.05), linear {l:.3} (±20 %)"
        );
    }
    for seed in 0..3 {
        let l = signal(EffectId::ContactFilter, Strength::LinearMde, seed);
        assert!(
            l < 2.0,
            "seed {seed}: contact_filter at 3 × linear MDE carries {l:.2} MDE (diagnosis: < 2)"
        );
    }
}

// ---- full-seed statistics (long; run with --ignored) -------------------------------------

#[test]
#[ignore]
fn full_seed_statistics_detection_and_false_positive_rates() {
    // CALIBRATION.md §6.3 thresholds with the default options (B = 499). T1: each effect at
    // medium strength (3 × secant orthogonalised MDE), 20 seeds at σ = 1.5 dB; power and top-1
    // ≥ 0.9, median gap shrink ≥ 0.5 and ≤ 1 wrong name on the seeds where medium exists in range; an
    // effect with < 5 such seeds is "cannot be detected with these data" at σ = 1.5 dB and
    // is measured again at σ = 0.5 dB (§6.2 T1 noise levels). T2: null FPR with the one-sided
    // 95 % Clopper–Pearson upper bound ≤ 0.02 over 500 seeds (≤ 4 named). Prints every
    // rate; fails on any miss.
    let o = CalibrationOptions::default();
    let mut misses = Vec::new();
    for &e in &EffectId::ALL {
        for sigma in [1.5, 0.5] {
            let mut sc = Scenario::single(e, 3.0);
            sc.sigma_db = sigma;
            let st = run_scenario(&sc, 0..20, &o).expect("runs");
            let n = st.reachable.max(1) as f64;
            let (power, top1) = (
                st.reachable_detected as f64 / n,
                st.reachable_correct as f64 / n,
            );
            let shrink = st.reachable_median_gap_ratio.map(|r| 1.0 - r);
            eprintln!(
                "T1 {} σ {sigma}: reached {}/20, power {power:.2}, top-1 {top1:.2}, shrink {shrink:?}, wrong {}, {:?}",
                e.name(),
                st.reachable,
                st.wrong,
                st.verdicts
            );
            if st.reachable < 5 {
                eprintln!("  cannot be detected with these data at medium strength, σ {sigma}");
                continue;
            }
            if power < 0.9 || top1 < 0.9 || shrink.is_none_or(|v| v < 0.5) || st.wrong > 1 {
                misses.push(format!("{} σ {sigma}", e.name()));
            }
            break;
        }
    }
    let st = run_scenario(&Scenario::null(), 0..500, &o).expect("runs");
    let fpr = st.wrong as f64 / st.runs as f64;
    eprintln!("T2 null: named in {}/{} ({fpr:.3})", st.wrong, st.runs);
    // One-sided 95 % Clopper–Pearson upper bound at n = 500: 4 → 0.018, 5 → 0.021.
    if st.wrong > 4 {
        misses.push(format!("null FPR {fpr:.3}"));
    }
    assert!(misses.is_empty(), "below the §6.3 thresholds: {misses:?}");
}
