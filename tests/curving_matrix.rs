//! Issue 3 follow-up: convergence matrix of the steady curving solve — the 9 default sweep
//! radii (100…300 m at 30…50 km/h) × µ {0.6, 0.3} × primary kx scale {1, 0.01}, plus the
//! 10.5 kN·m traction case (thesis-facts.md, "Curving of the C20 bogie"); 37 FASTSIM solves,
//! ≈ 10 s in the dev profile. Criteria: every case converges with residual < 5 N (the solver
//! tolerance), and within 150 iterations (work counter: the cases need 13–105 today; the
//! earlier pseudo-transient solver needed up to 581 and failed 16 of them).

use corrugation::engine::bogie::curving::{
    Bogie, CurvingCase, FrictionZones, solve_with_fallback, sweep,
};
use corrugation::engine::geometry::ContactGeometry;

#[test]
fn every_default_case_converges() {
    let g = ContactGeometry::s1002_bv50().expect("geometry");
    let reference = Bogie::c20_like();
    let mut failed = Vec::new();
    for scale in [1.0, 0.01] {
        let b = Bogie::c20_like()
            .with_primary_long_scale(scale)
            .expect("scale");
        for mu in [0.6, 0.3] {
            let cases: Vec<CurvingCase> = (0..9)
                .map(|k| {
                    let mut c =
                        CurvingCase::new(100.0 + 25.0 * k as f64, (30.0 + 2.5 * k as f64) / 3.6);
                    c.friction = FrictionZones::dry(mu);
                    c
                })
                .collect();
            for (c, r) in cases.iter().zip(sweep(&b, &g, &cases, &reference)) {
                match r {
                    Ok(s) if s.iterations > 150 => {
                        println!(
                            "kx×{scale} µ {mu} R {:.0}: {} iterations (> 150)",
                            c.radius_m, s.iterations
                        );
                        failed.push((scale, mu, c.radius_m));
                    }
                    Ok(s) => println!(
                        "kx×{scale} µ {mu} R {:.0}: ok, {} iterations, residual {:.2e}, AoA {:.2}/{:.2} mrad",
                        c.radius_m,
                        s.iterations,
                        s.residual,
                        s.wheelsets[0].angle_of_attack_rad * 1e3,
                        s.wheelsets[1].angle_of_attack_rad * 1e3
                    ),
                    Err(e) => {
                        println!("kx×{scale} µ {mu} R {:.0}: FAILED {e}", c.radius_m);
                        failed.push((scale, mu, c.radius_m));
                    }
                }
            }
        }
    }
    let mut c = CurvingCase::new(125.0, 32.5 / 3.6);
    c.traction_moment_nm = 10.5e3;
    match solve_with_fallback(&reference, &g, &c, &reference) {
        Ok(s) => println!("traction 10.5 kN·m: ok, {} iterations", s.iterations),
        Err(e) => {
            println!("traction: FAILED {e}");
            failed.push((1.0, 0.6, -125.0));
        }
    }
    assert!(
        failed.is_empty(),
        "not converged (kx scale, µ, R): {failed:?}"
    );
}
