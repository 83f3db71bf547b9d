//! Wheelset-on-rail contact (engine::contact::wheelset) on the Manchester benchmark
//! profiles (reference/contact-bank/MBench_S1002_v3.prw, MBench_UIC60_v3.prr): standard
//! gauge, 1:40 inclination, wheel radius 0.46 m, Fz 10 kN per wheel, µ 0.3, yaw 2.4 mrad per
//! mm of lateral shift.
//!
//! Checks: each patch sits at a contact point of the rigid geometry (ContactGeometry, tested
//! against brute force in tests/curving_geometry.rs) within one grid element; on the tread
//! the normal force and p_max agree with Hertz at the geometry's curvatures (5 %: the grid
//! solution of a non-quadratic gap); the vertical forces balance the load; free rolling
//! leaves no net moment about the axle; a two-point contact appears where the flange touches.

use corrugation::engine::contact::Material;
use corrugation::engine::contact::hertz::HertzContact;
use corrugation::engine::contact::wheelset::{
    self, PitchRate, WheelLoad, WheelsetCase, WheelsetResult,
};
use corrugation::engine::geometry::{ContactGeometry, LayoutParams, Side};
use corrugation::engine::profile::{RailProfile, WheelProfile};

fn read(rel: &str) -> String {
    let path = format!(
        "{}/reference/contact-bank/{rel}",
        env!("CARGO_MANIFEST_DIR")
    );
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn mbench() -> ContactGeometry {
    let wheel = WheelProfile::from_prw_str("MBench S1002", &read("MBench_S1002_v3.prw"), 0.46)
        .expect("wheel");
    let rail = RailProfile::from_prr_str(
        "MBench UIC60",
        &read("MBench_UIC60_v3.prr"),
        -(1.0_f64 / 40.0).atan(),
        false,
    )
    .expect("rail");
    ContactGeometry::new(wheel, rail, LayoutParams::default()).expect("geometry")
}

fn case(shift_mm: f64, step_m: f64) -> WheelsetCase {
    WheelsetCase {
        lateral_m: shift_mm * 1e-3,
        yaw_rad: 2.4e-3 * shift_mm,
        roll_rad: None,
        load: [WheelLoad::VerticalForce(10e3); 2],
        speed_m_s: 10.0,
        mu: 0.3,
        pitch: PitchRate::FreeRolling,
        grid_step_m: step_m,
        material: Material::STEEL,
        tolerance: 1e-6,
    }
}

/// Checks of one solved shift; returns whether it had two patches on one wheel.
fn check(g: &ContactGeometry, shift_mm: f64, r: &WheelsetResult, step_m: f64) -> bool {
    let rigid = g
        .rigid_contact(shift_mm * 1e-3, 2.4e-3 * shift_mm)
        .expect("rigid");
    for (k, side) in [Side::Left, Side::Right].into_iter().enumerate() {
        let fz = r.wheel_vertical_force_n[k];
        assert!(
            (fz / 10e3 - 1.0).abs() < 1e-5,
            "{shift_mm} mm {side:?}: vertical force {fz} N (10 kN, 1e-5)"
        );
    }
    let scale = 0.3 * 20e3 * 0.46;
    assert!(
        r.axle_moment_nm.abs() < 1e-5 * scale,
        "{shift_mm} mm: axle moment {} N m (free rolling)",
        r.axle_moment_nm
    );
    let mut two = false;
    for side in [Side::Left, Side::Right] {
        let pts: Vec<_> = r.patches.iter().filter(|p| p.side == side).collect();
        two |= pts.len() > 1;
        let rigid_pts = match side {
            Side::Left => &rigid.left,
            Side::Right => &rigid.right,
        };
        let main = pts
            .iter()
            .max_by(|a, b| a.normal_force_n.total_cmp(&b.normal_force_n))
            .expect("patch");
        // The loaded patch sits where the rigid geometry touches (its own lateral point moves
        // by less than one element when pressed in by ~0.05 mm).
        let d = rigid_pts
            .iter()
            .map(|c| (c.wheel_s_m - main.wheel_s_m).abs())
            .fold(f64::INFINITY, f64::min);
        assert!(
            d < step_m.max(0.5e-3),
            "{shift_mm} mm {side:?}: patch at s = {} mm, rigid points {:?}",
            main.wheel_s_m * 1e3,
            rigid_pts
                .iter()
                .map(|c| c.wheel_s_m * 1e3)
                .collect::<Vec<_>>()
        );
        for p in &pts {
            println!(
                "{shift_mm:5.1} mm {side:?}: s_w {:7.2} mm t_r {:7.2} mm angle {:6.3} r {:.5} m | Fn {:8.1} N Fx {:+8.1} Fs {:+8.1} N Mz {:+.4} N m | p_max {:6.0} MPa area {:5.1} mm² | ξ {:+.2e} η {:+.2e} φ {:+.3} 1/m slip {:.2} grid {}x{}",
                p.wheel_s_m * 1e3,
                p.rail_t_m * 1e3,
                p.contact_angle_rad,
                p.rolling_radius_m,
                p.normal_force_n,
                p.fx_n,
                p.fs_n,
                p.mz_nm,
                p.p_max_pa * 1e-6,
                p.contact_area_m2 * 1e6,
                p.creepage[0],
                p.creepage[1],
                p.creepage[2],
                p.slip_fraction,
                p.grid[0],
                p.grid[1]
            );
        }
        // Tread contact (one patch, small contact angle): Hertz at the geometry's curvatures.
        if pts.len() == 1 && main.contact_angle_rad.abs() < 0.1 {
            let c = rigid_pts[0];
            let (a1, b1) = (c.hertz_a_per_m(), c.hertz_b_per_m());
            let h = HertzContact::from_curvatures(a1, b1, main.normal_force_n, &Material::STEEL)
                .expect("hertz");
            let dp = main.p_max_pa / h.p_max_pa - 1.0;
            println!(
                "      Hertz: a {:.2} b {:.2} mm p0 {:.0} MPa; grid p_max {:+.2} %",
                h.a_m * 1e3,
                h.b_m * 1e3,
                h.p_max_pa * 1e-6,
                dp * 100.0
            );
            assert!(
                dp.abs() < 0.05,
                "{shift_mm} mm {side:?}: p_max {} vs Hertz {} (5 %)",
                main.p_max_pa,
                h.p_max_pa
            );
        }
    }
    two
}

/// Centred wheelset and a flange shift, 0.4 mm grid (fast): positions, loads, Hertz on the
/// tread, free rolling, and two patches on the flanging wheel.
#[test]
fn wheelset_tread_and_flange_contact() {
    let g = mbench();
    let r0 = wheelset::solve(&g, &case(0.0, 0.4e-3)).expect("centred");
    check(&g, 0.0, &r0, 0.4e-3);
    let mut saw_two = false;
    for shift in [6.0, 7.0, 8.0] {
        let r = wheelset::solve(&g, &case(shift, 0.4e-3)).expect("flange shift");
        saw_two |= check(&g, shift, &r, 0.4e-3);
    }
    assert!(saw_two, "no two-point contact found at shifts 6–8 mm");
}

/// The benchmark sweep at its 0.2 mm grid, shifts 0–10 mm (heavier; the figures for the
/// report; `cargo test --release --test contact_wheelset -- --ignored --nocapture`).
#[test]
#[ignore]
fn wheelset_mbench_sweep_0_to_10_mm() {
    let g = mbench();
    for shift in 0..=10 {
        let t0 = std::time::Instant::now();
        let r = wheelset::solve(&g, &case(shift as f64, 0.2e-3)).expect("solve");
        let dt = t0.elapsed().as_secs_f64();
        check(&g, shift as f64, &r, 0.2e-3);
        println!(
            "{shift:2} mm: {} patches, Ω r0/V − 1 = {:+.3e}, {} FFT products, {:.2} s",
            r.patches.len(),
            r.pitch_rate_relative,
            r.tangential_products,
            dt
        );
    }
}

/// Bad inputs get clear errors: a shift beyond flange contact, out-of-range fields.
#[test]
fn wheelset_bad_inputs() {
    let g = mbench();
    let e = wheelset::solve(&g, &case(29.0, 0.4e-3)).expect_err("beyond flange");
    println!("29 mm: {e}");
    let mut c = case(0.0, 0.4e-3);
    c.mu = -1.0;
    let e = wheelset::solve(&g, &c).expect_err("mu");
    assert!(e.to_string().contains("wheelset.mu"), "{e}");
    c = case(0.0, 0.4e-3);
    c.grid_step_m = 1e-7;
    let e = wheelset::solve(&g, &c).expect_err("step");
    assert!(e.to_string().contains("grid_step_m"), "{e}");
}
