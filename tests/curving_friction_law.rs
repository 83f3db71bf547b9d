//! Friction laws per contact in the curving equilibrium (issues 5/6; bogie::curving
//! `FrictionLaw`, passage.rs `FrictionModifier`, `solve_curving`, `modifier_zone_fixed_point`).
//!
//! With the friction modifier µ depends on the sliding velocity, µ(s) = µ∞ − (µ∞ − µ0)
//! exp(−s/s_c) (effects.rs `friction_modifier`). The curving solver evaluates each zone's law at
//! every contact's own sliding velocity s = V√(ξ² + η²) inside the creep law, so the leading
//! wheelset (large angle of attack, lateral slip) and the trailing one (near radial,
//! longitudinal slip) each find their own µ. Checks: µ per contact equals µ(V|γ|) of that
//! contact at the solved equilibrium (leading and trailing, printed); the law with r = 1 is
//! the constant law bit for bit; the former model (one µ per zone by a fixed point on the
//! zone's operating contact) is still reproduced when the law is forced to one µ per zone,
//! and agrees with the per-contact model on the leading wheelset; a case without equilibrium
//! fails with the residual; bad law parameters are typed errors.

use corrugation::engine::bogie::curving::{
    Bogie, ContactResult, CurvingCase, CurvingError, CurvingSolution, FrictionLaw, FrictionZones,
    RailSide, Zone, solve,
};
use corrugation::engine::geometry::{ContactGeometry, LayoutParams};
use corrugation::engine::growth::Rail;
use corrugation::engine::passage::{FrictionModifier, modifier_zone_fixed_point, solve_curving};
use corrugation::engine::profile::{RailProfile, WheelProfile};
use corrugation::engine::scenario::{self, Scenario, ScenarioRequest};
use serde_json::json;

fn modifier_scenario(radius_m: f64, speed_km_h: f64) -> Scenario {
    scenario::resolve(&ScenarioRequest {
        preset: Some("stockholm-r120".into()),
        overrides: Some(json!({ "radius_m": radius_m, "speed_km_h": speed_km_h,
            "effects": { "friction_modifier": { "enabled": true } } })),
        outputs: None,
    })
    .expect("scenario")
}

fn geometry() -> ContactGeometry {
    ContactGeometry::new(
        WheelProfile::s1002(),
        RailProfile::bv50(),
        LayoutParams::default(),
    )
    .expect("geometry")
}

/// Treated by the modifier: every low-rail contact, high-rail contacts outside the
/// gauge-face blend (passage.rs `modifier_treats`).
fn treated(c: &ContactResult) -> bool {
    c.rail == RailSide::Low || (c.zone == Zone::Crown && c.gauge_face_weight == 0.0)
}

/// The loaded low-rail contact of a wheelset.
fn low_main(sol: &CurvingSolution, i: usize) -> &ContactResult {
    sol.wheelsets[i]
        .contacts
        .iter()
        .filter(|c| c.rail == RailSide::Low)
        .max_by(|a, b| a.normal_force_n.total_cmp(&b.normal_force_n))
        .expect("low-rail contact")
}

/// The law itself: µ(0) = r µ_z, µ → µ_z for s ≫ s_c, the slope equals a central difference
/// (step 1e-6 m/s for s ≤ 5 s_c, tolerance 1e-6 relative), the modifier's µ(s) is this law (bit for bit:
/// passage.rs delegates), and the contact module's Polach form µ0 [(1 − A) e^(−Bw) + A] with
/// µ0 = r µ_z, A = 1/r, B = 1/s_c is the same function (tolerance 1e-14 relative), for a
/// rising (r 0.45, the modifier) and a falling (r 2, a dry-rail Polach law) characteristic.
#[test]
fn the_law_and_its_forms_agree() {
    for r in [0.45, 2.0] {
        let law = FrictionLaw::SlipVelocity {
            ratio_at_zero_slip: r,
            slip_velocity_scale_m_s: 0.1,
        };
        let mu_z = 0.35;
        assert!((law.mu(mu_z, 0.0) - r * mu_z).abs() < 1e-15);
        assert!((law.mu(mu_z, 10.0) - mu_z).abs() < 1e-15);
        let polach = law.contact_friction(mu_z);
        for sv in [0.0, 0.03, 0.084, 0.129, 0.5, 2.0] {
            let (a, b) = (law.mu(mu_z, sv), polach.mu_at(sv));
            assert!(
                (a - b).abs() <= 1e-14 * a,
                "r {r}, s {sv}: law {a} vs Polach form {b} (tol 1e-14 relative)"
            );
            // Slope where it is well above round-off (s ≤ 5 s_c).
            if sv > 0.0 && sv <= 0.5 {
                let h = 1e-6;
                let fd = (law.mu(mu_z, sv + h) - law.mu(mu_z, sv - h)) / (2.0 * h);
                let an = law.slope_s_per_m(mu_z, sv);
                assert!(
                    (fd - an).abs() <= 1e-6 * an.abs(),
                    "r {r}, s {sv}: slope {an} vs central difference {fd} (tol 1e-6 relative)"
                );
            }
        }
    }
    let fm = FrictionModifier {
        design_friction: 0.35,
        ratio_at_zero_slip: 0.45,
        slip_velocity_scale_m_s: 0.1,
    };
    for sv in [0.0, 0.084, 0.129] {
        assert_eq!(fm.mu(sv), fm.curving_law().mu(0.35, sv));
    }
    assert_eq!(FrictionLaw::Constant.mu(0.6, 0.3), 0.6);
    assert_eq!(FrictionLaw::Constant.slope_s_per_m(0.6, 0.3), 0.0);
}

/// At the solved stockholm-r120 equilibrium (30 km/h) with the modifier, every treated
/// contact's µ equals the law at its own sliding velocity, µ(V√(ξ² + η²)) (tolerance 1e-9;
/// the velocity itself to 1e-12 m/s), and every gauge-face contact's µ the blend
/// µ(s) + w (0.1 − µ(s)) of the crown law with the lubricated 0.1 (1e-9). The leading and
/// the trailing wheelset's low-rail contacts slide at different velocities and so have
/// different µ (printed; the trailing one slides about half as fast: required differ by
/// more than 0.01, measured ≈ 0.05). The residual is within the solver tolerance (5 N).
#[test]
fn each_contact_takes_the_law_at_its_own_slip() {
    let s = modifier_scenario(120.0, 30.0);
    let v = s.speed_m_s();
    let fm = FrictionModifier::of(&s).expect("effect on");
    let sol = solve_curving(&s, Rail::Low).expect("curving");
    assert!(sol.residual < 5.0, "residual {} N", sol.residual);
    for w in &sol.wheelsets {
        for c in &w.contacts {
            let sv = v * c.creepage_longitudinal.hypot(c.creepage_lateral);
            assert!(
                (c.sliding_velocity_m_s - sv).abs() <= 1e-12,
                "{:?}: sliding velocity {} vs V|γ| {sv} (tol 1e-12 m/s)",
                w.position,
                c.sliding_velocity_m_s
            );
            let expected = if treated(c) {
                fm.mu(sv)
            } else {
                let crown = fm.mu(sv);
                crown + c.gauge_face_weight * (s.spec().friction.high_rail_gauge_face - crown)
            };
            println!(
                "{:?} {:?} {:?}: N {:.0} N, ξ {:+.5}, η {:+.5}, s {:.4} m/s, µ {:.5} (law {:.5}), F ({:+.0}, {:+.0}) N, sliding {}",
                w.position,
                c.rail,
                c.zone,
                c.normal_force_n,
                c.creepage_longitudinal,
                c.creepage_lateral,
                sv,
                c.friction,
                expected,
                c.force_longitudinal_n,
                c.force_lateral_n,
                c.sliding
            );
            assert!(
                (c.friction - expected).abs() <= 1e-9,
                "{:?} {:?}: µ {} vs the law at its own slip {expected} (tol 1e-9)",
                w.position,
                c.rail,
                c.friction
            );
        }
    }
    let (lead, trail) = (low_main(&sol, 0), low_main(&sol, 1));
    println!(
        "low rail: leading µ {:.4} at {:.3} m/s, trailing µ {:.4} at {:.3} m/s",
        lead.friction, lead.sliding_velocity_m_s, trail.friction, trail.sliding_velocity_m_s
    );
    assert!(
        (lead.friction - trail.friction).abs() > 0.01,
        "leading and trailing low-rail µ {:.4} / {:.4} should differ by > 0.01",
        lead.friction,
        trail.friction
    );
}

/// The law with r = 1 (µ(s) = µ_z (1 − 0·e^(−s/s_c)) = µ_z exactly) gives the constant law's
/// equilibrium bit for bit: the per-contact evaluation adds no arithmetic to a constant µ
/// (R = 125 m, 32.5 km/h, µ 0.35 on the low rail and the crown). Tolerance: exact equality of
/// the wheelsets and the frame.
#[test]
fn a_flat_law_is_the_constant_law_bit_for_bit() {
    let g = geometry();
    let b = Bogie::c20_like();
    let mut constant = CurvingCase::new(125.0, 32.5 / 3.6);
    constant.friction = FrictionZones::dry(0.35);
    let mut flat = constant.clone();
    let law = FrictionLaw::SlipVelocity {
        ratio_at_zero_slip: 1.0,
        slip_velocity_scale_m_s: 0.1,
    };
    flat.friction.low_rail_law = law;
    flat.friction.high_rail_crown_law = law;
    let (a, f) = (
        solve(&b, &g, &constant).expect("constant"),
        solve(&b, &g, &flat).expect("flat law"),
    );
    assert_eq!(a.wheelsets, f.wheelsets);
    assert_eq!(
        (a.frame_lateral_m, a.frame_yaw_rad, a.iterations),
        (f.frame_lateral_m, f.frame_yaw_rad, f.iterations)
    );
}

/// The former model, forced to one µ per zone (`modifier_zone_fixed_point`: every contact of
/// a treated zone at µ of the zone's operating contact, relaxed fixed point over constant-µ
/// solves), still settles to its tolerance 1e-4 in µ within its 12 solves. On the leading
/// wheelset, whose low-rail contact set that zone µ, it agrees with the per-contact model:
/// µ within 0.005, angle of attack within 0.5 mrad (the trailing wheelset's lower µ moves
/// the bogie a little; measured in the note); the trailing low-rail contact's own µ lies
/// below the zone µ forced on it by more than 0.01 (it slides about half as fast).
#[test]
fn one_mu_per_zone_fixed_point_is_reproduced_and_agrees_on_the_leading_wheelset() {
    let s = modifier_scenario(120.0, 30.0);
    let v = s.speed_m_s();
    let fm = FrictionModifier::of(&s).expect("effect on");
    let fp = modifier_zone_fixed_point(&s).expect("fixed point");
    let per_contact = solve_curving(&s, Rail::Low).expect("per contact");
    let op = low_main(&fp.solution, 0);
    let mu_op = fm.mu(v * op.creepage_longitudinal.hypot(op.creepage_lateral));
    println!(
        "fixed point: zone µ low {:.5} crown {:.5}, {} solves, residual {:.2e}; µ(Vγ) of the leading low-rail contact {:.5}",
        fp.zone_friction[0], fp.zone_friction[1], fp.solves, fp.residual, mu_op
    );
    assert!(
        fp.residual <= 1e-4 && fp.solves <= 12,
        "fixed point residual {:.2e} after {} solves (tol 1e-4, 12 solves)",
        fp.residual,
        fp.solves
    );
    // The forced model: every low-rail contact at the zone µ (constant law).
    for w in &fp.solution.wheelsets {
        for c in w.contacts.iter().filter(|c| c.rail == RailSide::Low) {
            assert_eq!(c.friction, fp.zone_friction[0], "{:?}", w.position);
        }
    }
    assert!(
        (mu_op - fp.zone_friction[0]).abs() <= 1e-4,
        "zone µ {:.5} vs µ(Vγ) of its operating contact {mu_op:.5} (tol 1e-4, the loop's)",
        fp.zone_friction[0]
    );
    let (lead, trail) = (low_main(&per_contact, 0), low_main(&per_contact, 1));
    let d_aoa_mrad = (per_contact.wheelsets[0].angle_of_attack_rad
        - fp.solution.wheelsets[0].angle_of_attack_rad)
        * 1e3;
    println!(
        "per contact: leading µ {:.5} (zone {:.5}), AoA change {d_aoa_mrad:+.3} mrad; trailing µ {:.5} (zone {:.5}), trailing AoA {:+.3} vs {:+.3} mrad",
        lead.friction,
        fp.zone_friction[0],
        trail.friction,
        fp.zone_friction[0],
        per_contact.wheelsets[1].angle_of_attack_rad * 1e3,
        fp.solution.wheelsets[1].angle_of_attack_rad * 1e3,
    );
    assert!(
        (lead.friction - fp.zone_friction[0]).abs() <= 0.005,
        "leading low-rail µ {:.5} vs zone µ {:.5} (tol 0.005)",
        lead.friction,
        fp.zone_friction[0]
    );
    assert!(
        d_aoa_mrad.abs() <= 0.5,
        "leading AoA moved {d_aoa_mrad:+.3} mrad (tol 0.5)"
    );
    assert!(
        fp.zone_friction[0] - trail.friction > 0.01,
        "trailing low-rail µ {:.5} vs the zone µ forced on it {:.5} (expected lower by > 0.01)",
        trail.friction,
        fp.zone_friction[0]
    );
}

/// Issue 3's "a solver that fails to converge says so with the residual", with the
/// modifier's law per contact: 50 kN·m driving moment per wheelset needs 125 kN of
/// longitudinal creep force at r0 = 0.4 m, more than µ∞ ΣN ≈ 0.35 × 98 kN can give, so there
/// is no equilibrium: NotConverged with a finite residual above the tolerance 5 N, naming an
/// equation.
#[test]
fn a_case_without_equilibrium_fails_with_the_residual() {
    let g = geometry();
    let b = Bogie::c20_like();
    let mut c = CurvingCase::new(125.0, 32.5 / 3.6);
    let law = FrictionLaw::SlipVelocity {
        ratio_at_zero_slip: 0.45,
        slip_velocity_scale_m_s: 0.1,
    };
    c.friction = FrictionZones {
        low_rail_law: law,
        high_rail_crown_law: law,
        ..FrictionZones::dry(0.35)
    };
    c.traction_moment_nm = 5e4;
    match solve(&b, &g, &c) {
        Err(CurvingError::NotConverged {
            iterations,
            residual,
            equation,
        }) => {
            println!(
                "law per contact, 50 kN·m: not converged after {iterations} iterations, residual {residual:.3e} in {equation}"
            );
            assert!(
                residual.is_finite() && residual > 5.0,
                "residual {residual}"
            );
            assert!(!equation.is_empty());
        }
        other => panic!("expected NotConverged, got {other:?}"),
    }
}

/// Law parameters outside their ranges (r 0.05..=20, s_c 1e-3..=10 m/s) or NaN are typed
/// errors naming the zone's law, not panics.
#[test]
fn bad_law_parameters_are_rejected() {
    let g = geometry();
    let b = Bogie::c20_like();
    for (r, sc, zone) in [
        (0.0, 0.1, "low"),
        (f64::NAN, 0.1, "crown"),
        (0.45, 0.0, "gauge"),
        (0.45, f64::NAN, "low"),
        (25.0, 0.1, "crown"),
    ] {
        let law = FrictionLaw::SlipVelocity {
            ratio_at_zero_slip: r,
            slip_velocity_scale_m_s: sc,
        };
        let mut c = CurvingCase::new(125.0, 32.5 / 3.6);
        let field = match zone {
            "low" => {
                c.friction.low_rail_law = law;
                "friction.low_rail_law"
            }
            "crown" => {
                c.friction.high_rail_crown_law = law;
                "friction.high_rail_crown_law"
            }
            _ => {
                c.friction.high_rail_gauge_face_law = law;
                "friction.high_rail_gauge_face_law"
            }
        };
        match solve(&b, &g, &c) {
            Err(CurvingError::OutOfRange { field: f, .. }) => assert_eq!(f, field),
            other => panic!("expected OutOfRange for {field} (r {r}, s_c {sc}), got {other:?}"),
        }
    }
}

/// Diagnostic (run with `--ignored --nocapture`, release ≈ 10 s): per wheelset and contact
/// at R120/30 km/h and the guidance radii/speeds with the modifier: angle of attack,
/// creepages, sliding velocity, µ, creep forces; and the one-µ-per-zone fixed point beside it.
#[test]
#[ignore]
fn friction_law_table() {
    let mut cases = vec![(120.0, 30.0)];
    for i in 0..9 {
        cases.push((100.0 + 25.0 * i as f64, 30.0 + 2.5 * i as f64));
    }
    let print = |label: &str, sol: &CurvingSolution, r: f64, kmh: f64| {
        for w in &sol.wheelsets {
            println!(
                "R{r} {kmh} {label} {:?}: aoa {:+.3} mrad y {:+.2} mm it {}",
                w.position,
                w.angle_of_attack_rad * 1e3,
                w.lateral_m * 1e3,
                sol.iterations
            );
            for c in &w.contacts {
                println!(
                    "    {:?} {:?} N {:7.0} xi {:+.5} eta {:+.5} s {:.4} m/s mu {:.5} Fx {:+7.0} Fy {:+7.0} T/N {:.4} slide {} fsr {:.3}",
                    c.rail,
                    c.zone,
                    c.normal_force_n,
                    c.creepage_longitudinal,
                    c.creepage_lateral,
                    c.sliding_velocity_m_s,
                    c.friction,
                    c.force_longitudinal_n,
                    c.force_lateral_n,
                    c.traction_ratio,
                    c.sliding,
                    c.full_slip_ratio
                );
            }
        }
    };
    for (r, kmh) in cases {
        let s = modifier_scenario(r, kmh);
        let sol = solve_curving(&s, Rail::Low).expect("curving");
        print("per-contact", &sol, r, kmh);
        let fp = modifier_zone_fixed_point(&s).expect("fixed point");
        print("zone-fixed-point", &fp.solution, r, kmh);
    }
}
