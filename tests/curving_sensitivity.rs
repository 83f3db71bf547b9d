//! Issue 3 follow-up: why three thesis trends (thesis-facts.md, "Curving of the C20 bogie")
//! come out differently — sensitivity of the steady curving state to the two preset values
//! the thesis does not give (presets.md §1: primary longitudinal stiffness and wheelbase,
//! both [U]). Diagnostic, ≈ 30 solves: `cargo test --test curving_sensitivity -- --ignored
//! --nocapture`. Asserted: every case converges (residual < 5 N), and the leading angle of
//! attack falls monotonically as the primary yaw stiffness 2 kx b_p² falls (a softer yaw
//! spring can only let the wheelset steer further toward radial).
//!
//! Measured (S1002/BV50 1:40, cant 91 mm, FASTSIM), R = 125 m, 32.5 km/h, leading AoA (mrad):
//!
//! | kx scale (12 MN/m × s) | 1     | 0.3   | 0.1   | 0.03  | 0.01  |
//! |------------------------|-------|-------|-------|-------|-------|
//! | µ 0.6                  | 15.62 | 13.80 | 8.89  | 2.81  | 0.62  |
//! | µ 0.3                  | 14.69 | 14.24 | 10.98 | 7.58  | 3.33  |
//!
//! so µ 0.3 gives the larger AoA (thesis) once the primary yaw stiffness is below that of
//! the preset (kx ≤ 3.6 MN/m); with the preset the bogie is nearly rigid, both wheelsets sit
//! against opposite flanges (leading +6.3 mm, trailing −6.2 mm) and the AoA is set by the
//! flangeway clearance, not by friction. The thesis's soft-bogie ratio ≈ 3 lies between
//! scales 0.1 (1.8) and 0.03 (5.6); at 0.03 the leading lateral creep forces fall 34 % (high)
//! / 33 % (low) (thesis 69 % / 35 %). The low-rail full-sliding limit moves from 175–200 m
//! (2a = 2.2 m, preset) to 150–175 m with 2a = 1.8 m: it sits where the leading AoA (≈ the
//! low-rail lateral creepage) reaches ≈ 11 mrad, the full-slip creepage 3µN/(G a b C22) of
//! that contact patch.

use corrugation::engine::bogie::curving::{
    Bogie, CurvingCase, CurvingSolution, FrictionZones, RailSide, solve_with_fallback,
};
use corrugation::engine::geometry::ContactGeometry;

fn solve(g: &ContactGeometry, b: &Bogie, c: &CurvingCase) -> CurvingSolution {
    let s = solve_with_fallback(b, g, c, &Bogie::c20_like())
        .unwrap_or_else(|e| panic!("R {} m, kx {}: {e}", c.radius_m, b.primary_kx_n_per_m));
    assert!(s.residual < 5.0, "residual {}", s.residual);
    s
}

fn sum_eta(s: &CurvingSolution, w: usize, rail: RailSide) -> f64 {
    s.wheelsets[w]
        .contacts
        .iter()
        .filter(|c| c.rail == rail)
        .map(|c| c.force_lateral_n)
        .sum()
}

fn low_main(s: &CurvingSolution) -> &corrugation::engine::bogie::curving::ContactResult {
    s.wheelsets[0]
        .contacts
        .iter()
        .filter(|c| c.rail == RailSide::Low)
        .max_by(|a, b| a.normal_force_n.total_cmp(&b.normal_force_n))
        .expect("a low-rail contact")
}

#[test]
#[ignore = "diagnostic sensitivity study (~30 solves); run explicitly"]
fn primary_stiffness_and_wheelbase_sensitivity() {
    let g = ContactGeometry::s1002_bv50().expect("geometry");
    // 1. Primary longitudinal stiffness scale at R = 125 m, 32.5 km/h, µ 0.6 and 0.3.
    for mu in [0.6, 0.3] {
        let mut last = f64::INFINITY;
        let mut stiff: Option<CurvingSolution> = None;
        for scale in [1.0, 0.3, 0.1, 0.03, 0.01] {
            let b = Bogie::c20_like()
                .with_primary_long_scale(scale)
                .expect("scale");
            let mut c = CurvingCase::new(125.0, 32.5 / 3.6);
            c.friction = FrictionZones::dry(mu);
            let s = solve(&g, &b, &c);
            let (l, t) = (&s.wheelsets[0], &s.wheelsets[1]);
            let low = low_main(&s);
            let reduction = stiff.as_ref().map_or((0.0, 0.0), |s0| {
                (
                    1.0 - sum_eta(&s, 0, RailSide::High).abs()
                        / sum_eta(s0, 0, RailSide::High).abs(),
                    1.0 - sum_eta(&s, 0, RailSide::Low).abs() / sum_eta(s0, 0, RailSide::Low).abs(),
                )
            });
            println!(
                "µ {mu} kx×{scale:<5}: lead y {:+.2} mm AoA {:+.2} mrad | trail y {:+.2} mm AoA {:+.2} mrad | lead ΣFη high {:+.1} kN low {:+.1} kN (cut {:.0} %/{:.0} %) | lead low F/µN {:.3} sliding {} | {} it",
                l.lateral_m * 1e3,
                l.angle_of_attack_rad * 1e3,
                t.lateral_m * 1e3,
                t.angle_of_attack_rad * 1e3,
                sum_eta(&s, 0, RailSide::High) * 1e-3,
                sum_eta(&s, 0, RailSide::Low) * 1e-3,
                reduction.0 * 100.0,
                reduction.1 * 100.0,
                low.traction_ratio / low.friction,
                low.sliding,
                s.iterations
            );
            assert!(
                l.angle_of_attack_rad <= last + 1e-4,
                "µ {mu}: leading AoA rose from {last} to {} at kx × {scale}",
                l.angle_of_attack_rad
            );
            last = l.angle_of_attack_rad;
            if stiff.is_none() {
                stiff = Some(s);
            }
        }
    }
    // 2. Low-rail full sliding vs radius and wheelbase (2a = 2.2 m preset, [U]).
    for semi in [1.1, 1.0, 0.9] {
        for (r, v) in [(150.0, 35.0), (175.0, 37.5), (200.0, 40.0), (225.0, 42.5)] {
            let mut b = Bogie::c20_like();
            b.semi_wheelbase_m = semi;
            let c = CurvingCase::new(r, v / 3.6);
            let s = solve(&g, &b, &c);
            let low = low_main(&s);
            println!(
                "2a {:.1} m R {r:.0} m: lead AoA {:+.2} mrad, low rail η {:+.2e} ξ {:+.2e} F/µN {:.3} adhesion (V–J) {:.3} slip {:.2} sliding {}",
                2.0 * semi,
                s.wheelsets[0].angle_of_attack_rad * 1e3,
                low.creepage_lateral,
                low.creepage_longitudinal,
                low.traction_ratio / low.friction,
                low.adhesion_fraction,
                low.slip_fraction,
                low.sliding
            );
        }
    }
}
