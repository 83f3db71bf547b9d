//! The friction modifier's positive friction characteristic (issues 5 and 6; effects.rs
//! `friction_modifier`, passage.rs `FrictionModifier`): µ(s) = µ∞ − (µ∞ − µ0) exp(−s/s_c) in
//! the sliding velocity s = Vγ. Checks: the law and its slope; the full-sliding creep-force
//! tangent of the linear passage against the analytic derivation; the µ' = 0 limit against
//! the constant-µ passage bit for bit; the sign of the creep damper's work; growth with the
//! modifier against constant µ 0.3; the rejected combination with the falling dry-rail law.
//! Reduced scenarios (kinematic steady state, modal-list wheelset, 2 m segment) except where
//! the curving solver (µ(Vγ) per contact) or the FE wheelset is the point.

mod common;

use corrugation::engine::effects;
use corrugation::engine::growth::{self, Rail};
use corrugation::engine::observer::CollectingObserver;
use corrugation::engine::passage::{FrictionModifier, LinearPassage, Linearised, SteadyContact};
use corrugation::engine::scenario::{self, Scenario, ScenarioRequest};
use rustfft::num_complex::Complex64;
use serde_json::{Value, json};

fn full(ov: Value) -> Scenario {
    scenario::resolve(&ScenarioRequest {
        preset: Some("stockholm-r120".into()),
        overrides: Some(ov),
        outputs: None,
    })
    .expect("scenario")
}

fn reduced(overrides: Value) -> Scenario {
    common::reduced_stockholm(overrides).expect("scenario")
}

fn modifier_on() -> Value {
    json!({ "effects": { "friction_modifier": { "enabled": true } } })
}

fn constant(mu: f64) -> Value {
    json!({ "friction": { "low_rail": mu, "high_rail_crown": mu } })
}

fn default_modifier() -> FrictionModifier {
    let info = effects::info("friction_modifier").expect("registered");
    let d = |n: &str| {
        info.params
            .iter()
            .find(|p| p.name == n)
            .map(|p| p.default)
            .expect("parameter")
    };
    FrictionModifier {
        design_friction: d("friction"),
        ratio_at_zero_slip: d("friction_ratio_at_zero_slip"),
        slip_velocity_scale_m_s: d("slip_velocity_scale_m_s"),
    }
}

/// The law: µ(0) = r µ∞, µ → µ∞ at large slip, µ' > 0 and equal to a central difference of µ
/// (step 1e-6 m/s, tolerance 1e-6 relative); the defaults put µ at the R 120 m operating slip
/// (Vγ = 8.33 m/s × 0.0164 = 0.137 m/s, the curving solver's leading low-rail contact) at the
/// thesis' 0.3 (thesis-facts.md friction table; tolerance ±0.005) and µ∞ at its 0.35.
#[test]
fn the_characteristic_rises_to_the_design_friction() {
    let m = default_modifier();
    assert!((m.design_friction - 0.35).abs() < 1e-12);
    assert!((m.mu(0.0) - m.ratio_at_zero_slip * m.design_friction).abs() < 1e-15);
    assert!((m.mu(10.0) - m.design_friction).abs() < 1e-12);
    for s in [0.02, 0.05, 0.137, 0.3, 1.0] {
        let h = 1e-6;
        let fd = (m.mu(s + h) - m.mu(s - h)) / (2.0 * h);
        let an = m.slope_s_per_m(s);
        assert!(an > 0.0, "µ'({s}) = {an} is not positive");
        assert!(
            (fd - an).abs() <= 1e-6 * an.abs(),
            "µ'({s}): analytic {an} vs central difference {fd} (tol 1e-6 relative)"
        );
    }
    let op = m.mu(8.333 * 0.0164);
    assert!(
        (op - 0.30).abs() < 0.005,
        "µ at the R 120 m operating slip {op:.4}, expected 0.30 ± 0.005 (thesis-facts.md)"
    );
}

/// The linear passage's full-sliding tangents (`passage::linearise`: central differences of
/// T = µ(Vγ)N, relative step 1e-6) against the derivation ∂T/∂η = N µ'(s) V η/γ, ∂T/∂N =
/// µ(s), ∂c_y/∂η = ξ²/γ³ (passage.rs `FrictionModifier::full_sliding_tangents`) at the
/// leading low-rail contact (full sliding with the modifier, thesis-facts.md: "friction 0.3:
/// full sliding in all contacts"). Tolerance 1e-6 relative (truncation O(step²) ≈ 1e-12 and
/// round-off ε T/(step η) ≈ 1e-8 relative). The creep damper c_y ∂T/∂η is positive.
/// The passage's full-sliding tangents of one steady contact equal the derivation
/// (`FrictionModifier::full_sliding_tangents` at that contact's own µ'(s); tolerance 1e-6
/// relative).
fn assert_tangents_are_the_derivation(
    m: &FrictionModifier,
    st: &SteadyContact,
    lin: &Linearised,
    v: f64,
) {
    let (t_n, t_eta, cy_eta) = m.full_sliding_tangents(
        st.normal_force_n,
        st.creepage_longitudinal,
        st.creepage_lateral,
        v,
    );
    for (name, fd, an) in [
        ("dT/dN", lin.t_n, t_n),
        ("dT/deta", lin.t_eta, t_eta),
        ("dc_y/deta", lin.cy_eta, cy_eta),
    ] {
        assert!(
            (fd - an).abs() <= 1e-6 * an.abs(),
            "{:?} {name}: passage {fd:.9e} vs derivation {an:.9e} (tol 1e-6 relative)",
            st.wheelset
        );
    }
}

#[test]
fn full_sliding_tangent_matches_the_derivation() {
    let s = reduced(modifier_on());
    let p = LinearPassage::new(&s, Rail::Low).expect("passage");
    let st = &p.steady()[0];
    let lin = &p.linearisations()[0];
    assert!(st.full_sliding && st.friction_modified, "{st:?}");
    let m = FrictionModifier::of(&s).expect("effect on");
    let v = s.speed_m_s();
    assert_tangents_are_the_derivation(&m, st, lin, v);
    assert!(
        lin.cy0 * lin.t_eta > 0.0,
        "creep damper c_y dT/deta = {:.3e} N is not positive",
        lin.cy0 * lin.t_eta
    );
    // N µ' ≈ 48 kN × 0.5 s/m: the damper along the slip [N s/m].
    let damper = lin.cy0 * lin.t_eta / v;
    println!(
        "creep damper c_y dT/deta / V = {damper:.0} N s/m, µ = {:.4}",
        st.friction
    );
}

/// Full model (curving solver with the modifier's law per contact, FE wheelset), R 120 m,
/// 30 km/h, leading and trailing wheelset on the low rail: each steady contact's µ is the
/// law at its own sliding velocity V√(ξ² + η²) (tolerance 1e-9), so its creep force stays
/// within its own µN (T/(µN) ≤ 1.01: FASTSIM's 16 × 16 midpoint quadrature of the elliptic
/// bound overshoots µN by 0.7 % in full sliding; with one µ per zone the trailing contact
/// carried 1.12 µN of its own µ); the two wheelsets' µ differ (printed); and where a contact is in
/// full sliding by the linearisation's criterion (FASTSIM within 1 % of µN) its tangents
/// are the derivation's at that contact's own µ'(s) (tolerance 1e-6 relative, as
/// [`full_sliding_tangent_matches_the_derivation`]; the leading contact is, the trailing one
/// at 96 % of µN is not).
#[test]
fn full_model_each_wheelset_has_its_own_friction_and_tangent() {
    let s = full(
        json!({ "effects": { "friction_modifier": { "enabled": true },
                                      "trailing_wheelset": { "enabled": true } } }),
    );
    let m = FrictionModifier::of(&s).expect("effect on");
    let v = s.speed_m_s();
    let p = LinearPassage::new(&s, Rail::Low).expect("passage");
    let steady = p.steady();
    assert_eq!(steady.len(), 2, "leading and trailing: {steady:?}");
    let mut checked_tangent = 0;
    for (st, lin) in steady.iter().zip(p.linearisations()) {
        let sv = v * st.creepage_longitudinal.hypot(st.creepage_lateral);
        println!(
            "{:?}: µ {:.5} at {:.4} m/s, T/(µN) {:.4}, full sliding {}, dT/deta {:.4e} N",
            st.wheelset, st.friction, sv, st.traction_ratio, st.full_sliding, lin.t_eta
        );
        assert!(st.friction_modified, "{st:?}");
        assert!(
            (st.friction - m.mu(sv)).abs() <= 1e-9,
            "{:?}: µ {} vs µ(V|γ|) {} (tol 1e-9)",
            st.wheelset,
            st.friction,
            m.mu(sv)
        );
        assert!(
            st.traction_ratio <= 1.01,
            "{:?}: T/(µN) {} above its own µ (tol 1.01, FASTSIM quadrature)",
            st.wheelset,
            st.traction_ratio
        );
        if st.traction_ratio >= 0.99 {
            assert_tangents_are_the_derivation(&m, st, &lin, v);
            checked_tangent += 1;
        }
    }
    assert!(checked_tangent >= 1, "no contact in full sliding");
    assert!(
        (steady[0].friction - steady[1].friction).abs() > 0.01,
        "leading / trailing µ {:.4} / {:.4} should differ by > 0.01",
        steady[0].friction,
        steady[1].friction
    );
}

fn transfer_at(p: &LinearPassage) -> Vec<Complex64> {
    [
        0.2, 0.125, 0.1, 0.08, 0.063, 0.05, 0.045, 0.04, 0.0315, 0.02, 0.01, 0.005,
    ]
    .iter()
    .map(|l| p.transfer(1.0 / l))
    .collect()
}

/// µ' = 0 (`friction_ratio_at_zero_slip` 1, `friction` 0.3) is the thesis' constant-µ 0.3
/// case: H must equal the constant-friction passage's bit for bit — with the kinematic
/// estimate (reduced) and with the curving solver and the FE wheelset (the solver's law
/// µ∞ (1 − 0·e^(−s/s_c)) is µ∞ exactly). Tolerance: exact equality.
#[test]
fn constant_limit_reproduces_constant_friction_bit_for_bit() {
    let flat = json!({ "effects": { "friction_modifier": {
        "enabled": true, "friction": 0.3, "friction_ratio_at_zero_slip": 1.0 } } });
    for mk in [reduced as fn(Value) -> Scenario, full] {
        let a = LinearPassage::new(&mk(flat.clone()), Rail::Low).expect("modifier");
        let b = LinearPassage::new(&mk(constant(0.3)), Rail::Low).expect("constant");
        assert_eq!(transfer_at(&a), transfer_at(&b));
        assert_eq!(a.mean_wear_per_passage_m(), b.mean_wear_per_passage_m());
    }
}

/// Energy: the creep-force fluctuation answers the lateral creepage fluctuation G with
/// Q = −q_G G, so its mean power on the slip velocity V G is P = −½ V Re(q_G) |G|² (per unit
/// irregularity²). With the positive characteristic the slip-tangent part of q_G,
/// c_y (lag) ∂T/∂η, has Re > 0 at every frequency (dissipative, Re lag > 0 for the first-order
/// creep lag) and P ≤ 0; Polach's falling dry-rail law (`slip_velocity_friction`, at the same
/// µ 0.3 in full sliding) gives the opposite sign — the test would fail on a law that feeds
/// the oscillation. 40–400 Hz, 25 points; tolerance 0 (sign).
#[test]
fn positive_characteristic_is_a_dissipative_creep_damper() {
    let cases = [
        ("friction modifier", modifier_on(), 1.0),
        (
            "falling (Polach) at µ 0.3",
            json!({ "friction": { "low_rail": 0.3, "high_rail_crown": 0.3 },
                    "effects": { "slip_velocity_friction": { "enabled": true } } }),
            -1.0,
        ),
    ];
    for (name, ov, sign) in cases {
        let s = reduced(ov);
        let p = LinearPassage::new(&s, Rail::Low).expect("passage");
        let lin = &p.linearisations()[0];
        assert!(p.steady()[0].full_sliding, "{name}: not in full sliding");
        let v = s.speed_m_s();
        for i in 0..25 {
            let f = 40.0 * 10f64.powf(i as f64 / 24.0);
            let c = &p.creepage_chain(f / v)[0];
            let slip_part = c.q_g_n - lin.t0 * lin.cy_eta;
            assert!(
                sign * slip_part.re > 0.0,
                "{name}, {f:.0} Hz: Re(c_y lag dT/deta) = {:.3e} N has the wrong sign",
                slip_part.re
            );
            let power = -0.5 * v * c.q_g_n.re * c.lateral_creepage.norm_sqr();
            if sign > 0.0 {
                assert!(
                    power <= 0.0,
                    "{name}, {f:.0} Hz: the creep force feeds the slip, P = {power:.3e} W"
                );
            }
        }
    }
}

/// Growth rates of one iteration on the low rail, dB per 1e5 passages, in the 1/3-octave
/// bands of 4–14 cm (centres 40–125 mm).
fn corrugation_band_rates(s: &Scenario) -> Vec<(f64, f64)> {
    let mut obs = CollectingObserver::default();
    growth::run(s, None, &mut obs).expect("run");
    let it = obs.iterations.last().expect("one iteration");
    let rail = it.rails.iter().find(|r| r.rail == Rail::Low).expect("low");
    growth::output_axes(s)
        .band_centres_m
        .iter()
        .zip(&rail.growth_rate_db_per_1e5_passages)
        .filter(|(c, _)| (0.04..=0.125).contains(*c))
        .map(|(c, r)| (*c, *r))
        .collect()
}

/// A reduced growth run (one iteration, ISO 3095 roughness): constant µ 0.3 lets the 40 mm
/// band grow (+1.5 dB/1e5 measured; the thesis' "roughness worn off" is not reproduced,
/// `validate`), the friction modifier wears every band of 4–14 cm off (field: "after
/// grinding and applying a friction modifier, corrugation did not redevelop",
/// thesis-facts.md). Tolerance: the modifier's largest band rate < 0 dB/1e5 and below the
/// constant-µ one.
#[test]
fn reduced_growth_with_the_modifier_wears_the_band_off() {
    let rates = |ov: Value| {
        let mut o = json!({ "max_wear_steps": 1, "evaluate": { "rails": ["low"] } });
        scenario::merge_patch(&mut o, &ov);
        corrugation_band_rates(&reduced(o))
    };
    let flat = rates(constant(0.3));
    let fm = rates(modifier_on());
    let max = |r: &[(f64, f64)]| r.iter().map(|x| x.1).fold(f64::NEG_INFINITY, f64::max);
    println!("constant µ 0.3: {flat:?}\nfriction modifier: {fm:?}");
    assert!(
        max(&fm) < 0.0 && max(&fm) < max(&flat),
        "friction modifier: max band {:.2} dB/1e5 (constant µ 0.3: {:.2})",
        max(&fm),
        max(&flat)
    );
}

/// Both friction laws on is refused when the scenario is validated (so the API answers 422
/// at submission), naming the modifier's field and the effect it conflicts with; the
/// passages keep their own check (`FrictionModifier::check`) for scenarios built by hand.
#[test]
fn the_modifier_and_the_falling_law_are_not_combined() {
    let mut ov = json!({ "numerics": { "segment_length_m": 2.0, "dx_m": 1.0e-3,
                                       "steady_state": "kinematic_estimate" } });
    scenario::merge_patch(
        &mut ov,
        &json!({ "effects": { "friction_modifier": { "enabled": true },
                              "slip_velocity_friction": { "enabled": true } } }),
    );
    let err = scenario::resolve(&ScenarioRequest {
        preset: Some("stockholm-r120".into()),
        overrides: Some(ov),
        outputs: None,
    })
    .expect_err("both friction laws on must be refused");
    let scenario::ScenarioError::Invalid(fields) = &err else {
        panic!("expected a field error, got {err}");
    };
    assert!(
        fields
            .iter()
            .any(|f| f.field == "effects.friction_modifier.enabled"
                && f.allowed
                    .as_deref()
                    .is_some_and(|a| a.contains("slip_velocity_friction"))),
        "the error names both effects: {err}"
    );
    // One effect at a time is accepted (the check is the pair, not either law).
    for one in ["friction_modifier", "slip_velocity_friction"] {
        reduced(json!({ "effects": { one: { "enabled": true } } }));
    }
}

/// Diagnostic (run with `--ignored --nocapture`): why the modifier does or does not remove
/// the growth, full model (curving solver, FE wheelset) at the guidance radii/speeds. Per
/// case: the operating point (µ, slip velocity, full sliding, the damper N µ'), the largest
/// 4–14 cm band growth rate (−Re H × 8.686e5, dB/1e5, 9-point band mean) for constant µ 0.3
/// and the modifier variants, and at the growth peak inside the worst band the chain: loop
/// gain, forces, the wear terms, and the band rate with the creep damper scaled ×0, ×3 and
/// ×10 (counterfactuals: how much of the modifier's effect is the damper; a steeper
/// characteristic) and without the lateral creep modulation.
#[test]
#[ignore]
fn modifier_chain_table() {
    use corrugation::engine::passage::ChainSwitches;
    let band = |p: &LinearPassage, c: f64, sw: &ChainSwitches| {
        (0..9)
            .map(|j| {
                let lam = c * 2f64.powf((j as f64 - 4.0) / 24.0);
                -p.creepage_chain_with(1.0 / lam, sw)
                    .iter()
                    .map(|x| x.total.re)
                    .sum::<f64>()
                    * 8.686e5
            })
            .sum::<f64>()
            / 9.0
    };
    let centres = [0.125, 0.1, 0.08, 0.063, 0.05, 0.04];
    for (r, kmh) in [
        (100.0, 30.0),
        (120.0, 30.0),
        (150.0, 35.0),
        (200.0, 40.0),
        (300.0, 50.0),
    ] {
        for (label, ov) in [
            ("mu 0.3", constant(0.3)),
            ("fm", modifier_on()),
            (
                "fm steepest",
                json!({ "effects": { "friction_modifier": { "enabled": true,
                    "friction_ratio_at_zero_slip": 0.05, "slip_velocity_scale_m_s": 0.07 } } }),
            ),
            (
                "fm r 0.2",
                json!({ "effects": { "friction_modifier": { "enabled": true,
                    "friction_ratio_at_zero_slip": 0.2 } } }),
            ),
        ] {
            let mut o = json!({ "radius_m": r, "speed_km_h": kmh });
            scenario::merge_patch(&mut o, &ov);
            let s = full(o);
            let v = s.speed_m_s();
            let p = LinearPassage::new(&s, Rail::Low).expect("passage");
            let st = &p.steady()[0];
            let lin = &p.linearisations()[0];
            let m = ChainSwitches::MODEL;
            let rates: Vec<f64> = centres.iter().map(|c| band(&p, *c, &m)).collect();
            let (iw, worst) = rates
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.total_cmp(b.1))
                .map(|(i, x)| (i, *x))
                .unwrap_or((0, 0.0));
            let c = centres[iw];
            // The chain at the growth peak inside the worst band (the band mean hides a sharp
            // resonance: at the band centre H may even wear off).
            let peak = (0..=60)
                .map(|j| c * 2f64.powf((j as f64 - 30.0) / 180.0))
                .min_by(|a, b| p.transfer(1.0 / a).re.total_cmp(&p.transfer(1.0 / b).re))
                .unwrap_or(c);
            let ch = &p.creepage_chain(1.0 / peak)[0];
            let scaled = |k: f64| {
                band(
                    &p,
                    c,
                    &ChainSwitches {
                        creep_damper: k,
                        ..ChainSwitches::MODEL
                    },
                )
            };
            let no_mod = band(
                &p,
                c,
                &ChainSwitches {
                    lateral_creep_modulation: 0.0,
                    ..ChainSwitches::MODEL
                },
            );
            println!(
                "R{r} {kmh} km/h {label:12}: mu {:.3} s {:.3} m/s slide {} damper {:5.0} N s/m | max band {:.0} mm {worst:+.1} dB/1e5 (bands {}) | at {:.0} Hz: loop {:.2}, wear creepage {:+.2e} slip tangent {:+.2e} normal {:+.2e} contact point {:+.2e}; damper x0 {:+.1} x3 {:+.1} x10 {:+.1}, no q_P {:+.1} [{}]",
                st.friction,
                v * st.creepage_longitudinal.hypot(st.creepage_lateral),
                st.full_sliding,
                lin.cy0 * lin.t_eta / v,
                c * 1e3,
                rates
                    .iter()
                    .map(|x| format!("{x:+.1}"))
                    .collect::<Vec<_>>()
                    .join(" "),
                v / peak,
                ch.loop_gain.norm(),
                ch.wear_creepage.re,
                ch.wear_via_slip_tangent.re,
                ch.wear_via_normal_force.re,
                ch.wear_contact_point_shift.re,
                scaled(0.0),
                scaled(3.0),
                scaled(10.0),
                no_mod,
                st.source
            );
            println!(
                "    peak {:.1} mm: -Re H {:+.2e}, |P| {:.3e} N/m, |G| {:.3e} 1/m, |Q| {:.3e}, Q from normal {:.3e}, from creepage {:.3e}, from flange {:.3e}; other wheel Q from [normal, creepage, flange] [{:.2e} {:.2e} {:.2e}]; wear via [P_e, Q_e, P_o, Q_o] [{:+.2e} {:+.2e} {:+.2e} {:+.2e}]",
                peak * 1e3,
                -ch.total.re,
                ch.normal_force.norm(),
                ch.lateral_creepage.norm(),
                ch.lateral_force.norm(),
                ch.lateral_force_from_normal.norm(),
                ch.lateral_force_from_creepage.norm(),
                ch.lateral_force_from_flange.norm(),
                ch.other_lateral_force_from[0].norm(),
                ch.other_lateral_force_from[1].norm(),
                ch.other_lateral_force_from[2].norm(),
                ch.wear_creepage_via[0].re,
                ch.wear_creepage_via[1].re,
                ch.wear_creepage_via[2].re,
                ch.wear_creepage_via[3].re,
            );
        }
    }
}

fn time_domain(ov: &Value, model: &str) -> Scenario {
    let mut o = json!({
        "max_wear_steps": 1,
        "track": { "bays": 30 },
        "evaluate": { "rails": ["low"] },
        "numerics": { "passage_model": model, "segment_length_m": 0.8,
                      "dx_m": 5.0e-4, "time_step_s": 2.0e-5,
                      "contact_grid_nx": 16, "contact_grid_ny": 16 },
    });
    scenario::merge_patch(&mut o, ov);
    full(o)
}

/// The time-domain passage with the modifier (online Polach law with µ(Vγ) per step; the
/// post-processed non-Hertzian contact with the rising law itself, evaluated on each
/// element's local slip, issue 6/5), one growth step on the reduced time-domain scenario of
/// tests/growth_time_domain.rs (0.8 m, dt 2e-5 s, 16 × 16, curving solver, FE wheelset).
/// Checks: µ' = 0 (ratio 1, friction 0.3) gives the constant-µ 0.3 band rates bit for bit;
/// the modifier lowers the worst 4–14 cm band by more than 10 dB/1e5 (measured: 40 mm +21.8
/// → −1.6 dB/1e5, −1.7 with one Coulomb µ(Vγ) per evaluation before; the linear passage on
/// the same scenario +26.9 → +3.5).
#[test]
fn time_domain_step_with_the_modifier() {
    let flat = json!({ "effects": { "friction_modifier": {
        "enabled": true, "friction": 0.3, "friction_ratio_at_zero_slip": 1.0 } } });
    let td = |ov: &Value| corrugation_band_rates(&time_domain(ov, "time_domain"));
    let c = td(&constant(0.3));
    assert_eq!(c, td(&flat), "µ' = 0 differs from constant µ 0.3");
    let fm = td(&modifier_on());
    let max = |r: &[(f64, f64)]| r.iter().map(|x| x.1).fold(f64::NEG_INFINITY, f64::max);
    println!("time domain, constant µ 0.3: {c:?}\ntime domain, modifier: {fm:?}");
    assert!(
        max(&fm) < max(&c) - 10.0,
        "time domain: modifier max band {:.2} vs constant µ 0.3 {:.2} dB/1e5 (tol: 10 lower)",
        max(&fm),
        max(&c)
    );
}

/// Diagnostic (run with `--ignored --nocapture`): the table of
/// [`time_domain_step_with_the_modifier`] with the linear passage beside it.
#[test]
#[ignore]
fn time_domain_step_table() {
    for (label, ov) in [("mu 0.3", constant(0.3)), ("fm", modifier_on())] {
        for model in ["linear_frequency", "time_domain"] {
            let r = corrugation_band_rates(&time_domain(&ov, model));
            println!(
                "{label:7} {model:17}: {}",
                r.iter()
                    .map(|(c, x)| format!("{:.0}mm {x:+.1}", c * 1e3))
                    .collect::<Vec<_>>()
                    .join(" ")
            );
        }
    }
}

/// Full model (curving solver with µ(Vγ) per contact, FE wheelset), R 120 m, 30 km/h: the
/// modifier against constant µ 0.3 on the transfer function's 4–14 cm band rates (−Re H ×
/// 8.686e5 dB/1e5, 9-point band means). Measured: the 40 mm band (208 Hz) +25.9 → +3.1
/// dB/1e5 (+3.13 with one µ per zone, +3.08 per contact), every other band negative in both. The modifier cuts the growth but does not
/// remove it here (issue 6 must-show not reached; `modifier_chain_table` shows a creep
/// damper ≈ 3× steeper would). Tolerance: the modifier's largest band rate below a quarter
/// of the constant-µ one.
#[test]
fn full_model_modifier_cuts_the_corrugation_band_growth() {
    let rate = |ov: Value| {
        let p = LinearPassage::new(&full(ov), Rail::Low).expect("passage");
        [0.125, 0.1, 0.08, 0.063, 0.05, 0.04]
            .iter()
            .map(|c| {
                (0..9)
                    .map(|j| {
                        -p.transfer(1.0 / (c * 2f64.powf((j as f64 - 4.0) / 24.0)))
                            .re
                    })
                    .sum::<f64>()
                    / 9.0
                    * 8.686e5
            })
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let (flat, fm) = (rate(constant(0.3)), rate(modifier_on()));
    println!("max 4-14 cm band: constant µ 0.3 {flat:+.2}, modifier {fm:+.2} dB/1e5");
    assert!(
        flat > 0.0 && fm < 0.25 * flat,
        "modifier {fm:.2} dB/1e5 vs constant µ 0.3 {flat:.2} (tol: below a quarter)"
    );
}
