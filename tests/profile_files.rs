//! Issue 3, "S1002 and 60E1 reproduce the check values and the benchmark profile files to
//! 1e-3 mm": the analytic profiles against the Manchester contact-benchmark files
//! reference/contact-bank/MBench_S1002_v3.prw and MBench_UIC60_v3.prr.

use corrugation::engine::profile::{RailProfile, WheelProfile, file};

const PRW: &str = "contact-bank/MBench_S1002_v3.prw";
const PRR: &str = "contact-bank/MBench_UIC60_v3.prr";

/// Read a reference file the repository carries under `reference/`.
fn read(rel: &str) -> String {
    let path = format!("{}/reference/{rel}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// Every point of MBench_S1002_v3.prw lies on the closed-form S1002 with y_prw = −s
/// (published-tables.md §2.6: "398 points, max deviation < 1e-4 mm"). Tolerance 1e-3 mm.
#[test]
fn s1002_matches_benchmark_file() {
    let raw = file::parse_simpack(&read(PRW)).expect("parse prw");
    let wheel = WheelProfile::s1002();
    let mut max_dev_mm: f64 = 0.0;
    for &(y, z) in &raw.points_m {
        let s = -y;
        if s < -69.0e-3 {
            continue; // the analytic domain stops 1 mm short of the vertical flange back
        }
        max_dev_mm = max_dev_mm.max((wheel.eval(s).value_m - z).abs() * 1e3);
    }
    println!(
        "S1002 vs MBench_S1002_v3.prw: {} points, max vertical deviation {max_dev_mm:.2e} mm",
        raw.points_m.len()
    );
    assert!(raw.points_m.len() >= 390, "expected ~398 points");
    assert!(
        max_dev_mm < 1e-3,
        "S1002 deviates {max_dev_mm} mm from the benchmark file (published-tables.md §2.6, tol 1e-3 mm)"
    );
    // The loader reproduces the closed form between the file's points too (spline through
    // points 0.35 mm apart; tolerance 1e-3 mm on tread and flange, away from the flange back).
    let loaded = WheelProfile::from_prw_str("MBench S1002", &read(PRW), 0.40).expect("load prw");
    let mut max_interp_mm: f64 = 0.0;
    let mut s = -65.0e-3;
    while s < 59.0e-3 {
        max_interp_mm =
            max_interp_mm.max((loaded.eval(s).value_m - wheel.eval(s).value_m).abs() * 1e3);
        s += 0.0137e-3;
    }
    println!(
        "S1002 loaded from .prw vs closed form, s in [-65, 59] mm: max {max_interp_mm:.2e} mm"
    );
    assert!(
        max_interp_mm < 1e-3,
        "loaded prw deviates {max_interp_mm} mm (tol 1e-3 mm)"
    );
}

/// Normal distance (m) of a point (t, depth) from the analytic rail surface.
fn normal_distance(rail: &RailProfile, t: f64, depth: f64) -> f64 {
    let p = rail.eval(t);
    (depth + p.value_m) / (1.0 + p.slope * p.slope).sqrt()
}

/// MBench_UIC60_v3.prr, after removing its 1:40 cant, lies on the analytic 60E1 head
/// (R300/R80/R13 + 1:20 flank, published-tables.md §2.6 "fitted ... residuals below 1e-3 mm").
/// A least-squares rigid fit (rotation, two shifts) finds the cant; tolerance 1e-3 mm over the
/// head down to 32 mm below the crown (below that the file turns into the head-web fillet).
#[test]
fn uic60_matches_benchmark_file() {
    let raw = file::parse_simpack(&read(PRR)).expect("parse prr");
    let rail = RailProfile::uic60_60e1();
    // Gauss–Newton on (angle, dt, dz): point (y, z) -> (y cos a + z sin a + dt, -y sin a + z cos a + dz).
    let mut q = [0.0_f64, 0.0, 0.0];
    // Start: crown of the file at the origin, cant guess −1/40.
    let top = raw
        .points_m
        .iter()
        .copied()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .expect("points");
    q[0] = -(1.0_f64 / 40.0).atan();
    let tr = |q: &[f64; 3], y: f64, z: f64| {
        let (sa, ca) = q[0].sin_cos();
        (y * ca + z * sa + q[1], -y * sa + z * ca + q[2])
    };
    let (t0, z0) = tr(&q, top.0, top.1);
    q[1] = -t0 - 7.5e-3;
    q[2] = -z0;
    let used = |q: &[f64; 3], y: f64, z: f64| {
        let (t, d) = tr(q, y, z);
        d < 32e-3 && t.abs() < rail.domain_m.1
    };
    for _ in 0..30 {
        let mut jtj = [[0.0; 3]; 3];
        let mut jtr = [0.0; 3];
        for &(y, z) in &raw.points_m {
            if !used(&q, y, z) {
                continue;
            }
            let (t, d) = tr(&q, y, z);
            let r = normal_distance(&rail, t, d);
            let mut g = [0.0; 3];
            for k in 0..3 {
                let mut qp = q;
                let h = 1e-8;
                qp[k] += h;
                let (tp, dp) = tr(&qp, y, z);
                g[k] = (normal_distance(&rail, tp, dp) - r) / h;
            }
            for i in 0..3 {
                jtr[i] += g[i] * r;
                for j in 0..3 {
                    jtj[i][j] += g[i] * g[j];
                }
            }
        }
        let dq = solve3(jtj, jtr);
        for k in 0..3 {
            q[k] -= dq[k];
        }
    }
    let mut max_mm: f64 = 0.0;
    let mut n = 0;
    for &(y, z) in &raw.points_m {
        if used(&q, y, z) {
            let (t, d) = tr(&q, y, z);
            max_mm = max_mm.max(normal_distance(&rail, t, d).abs() * 1e3);
            n += 1;
        }
    }
    println!(
        "60E1 vs MBench_UIC60_v3.prr: {n} points to 32 mm depth, fitted cant {:.6} rad (1:40 = {:.6}), max normal deviation {max_mm:.2e} mm",
        q[0],
        (1.0_f64 / 40.0).atan()
    );
    assert!(n > 300, "too few file points used: {n}");
    assert!(
        (q[0].abs() - (1.0_f64 / 40.0).atan()).abs() < 1e-4,
        "fitted cant {} rad is not 1:40",
        q[0]
    );
    assert!(
        max_mm < 1e-3,
        "60E1 deviates {max_mm} mm from the benchmark file (tol 1e-3 mm)"
    );

    // The loader (un-cant by −atan(1/40), centre at mid-width 14 mm down) gives the same head.
    let loaded =
        RailProfile::from_prr_str("MBench UIC60", &read(PRR), -(1.0_f64 / 40.0).atan(), false)
            .expect("load prr");
    let mut max_load_mm: f64 = 0.0;
    let mut t = -35.0e-3;
    while t < 35.0e-3 {
        max_load_mm = max_load_mm.max((loaded.eval(t).value_m - rail.eval(t).value_m).abs() * 1e3);
        t += 0.0173e-3;
    }
    println!("60E1 loaded from .prr vs analytic, |t| < 35 mm: max vertical {max_load_mm:.2e} mm");
    assert!(
        max_load_mm < 1e-3,
        "loaded prr deviates {max_load_mm} mm vertically (tol 1e-3 mm)"
    );
}

fn solve3(a: [[f64; 3]; 3], b: [f64; 3]) -> [f64; 3] {
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(a);
    let mut x = [0.0; 3];
    for k in 0..3 {
        let mut m = a;
        for i in 0..3 {
            m[i][k] = b[i];
        }
        x[k] = det(m) / d;
    }
    x
}
