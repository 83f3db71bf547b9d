//! Combined track + wheelset stepping (issue 4): static limits against the full FE model and
//! bit-for-bit determinism.

use std::sync::Arc;

use corrugation::engine::structure::{RailLoad, StructureSystem, WheelLoad};
use corrugation::engine::track::{TrackDirection, TrackModel};
use corrugation::engine::wheelset::{WheelDirection, WheelsetModel};

fn system(dt: f64) -> (Arc<TrackModel>, Arc<WheelsetModel>, StructureSystem) {
    let track = Arc::new(TrackModel::from_preset("bv50-ballasted-metro").expect("track preset"));
    let ws = Arc::new(WheelsetModel::c20_like().expect("wheelset preset"));
    let sys = StructureSystem::new(track.clone(), &[ws.clone(), ws.clone()], dt).expect("system");
    (track, ws, sys)
}

/// A constant force held on the rail settles to the static deflection of the FULL FE model
/// (K⁻¹ f by the banded direct solve at 0 Hz): checks the modal reduction with its static
/// residual, the input/output maps at a moving-load position between nodes, and the stepper.
/// Reference: the full FE static solution; tolerance 0.5 % (transient left after 0.6 s).
/// Also: a wheel force reaches the wheelset only, and the system is bit-identical on rerun.
#[test]
fn static_limit_and_determinism() {
    let (track, ws, mut sys) = system(1e-4);
    let x = track.middle_midspan_x_m() + 0.071;
    let p = track.rail_point(0, x).expect("point");
    let load = [RailLoad {
        rail: 0,
        x_m: x,
        vertical_n: 5e4,
        lateral_n: 1e4,
    }];
    let wl = [WheelLoad {
        wheelset: 1,
        wheel: 0,
        longitudinal_n: 0.0,
        lateral_n: 0.0,
        vertical_n: 1e3,
    }];
    let mut trace = Vec::new();
    for _ in 0..6000 {
        sys.step(&load, &wl).expect("step");
        trace.push(sys.rail_motion(0, x).expect("motion").vertical_m);
    }
    for (dir, f) in [
        (TrackDirection::Vertical, 5e4),
        (TrackDirection::Lateral, 1e4),
    ] {
        let stat = track.receptance_full(dir, &p, &p, &[0.0]).expect("full")[0].re * f;
        let m = sys.rail_motion(0, x).expect("motion");
        let got = match dir {
            TrackDirection::Vertical => m.vertical_m,
            TrackDirection::Lateral => m.lateral_m,
        };
        assert!(
            (got - stat).abs() / stat.abs() < 5e-3,
            "{dir:?} static deflection {got:e} m vs full FE {stat:e} m (tol 0.5 %)"
        );
    }
    // The other wheelset saw no load; wheelset 1 moved down.
    let w0 = sys.wheel_motion(0, 0).expect("w");
    let w1 = sys.wheel_motion(1, 0).expect("w");
    assert!(
        w0.vertical_m == 0.0 && w1.vertical_m > 0.0,
        "wheel loads reach only their wheelset"
    );
    // Wheelset static receptance (modal + residual at 0 Hz) equals K⁻¹ by a dense solve.
    let h0 = ws
        .receptance(
            (0, WheelDirection::Vertical),
            (0, WheelDirection::Vertical),
            0.0,
        )
        .expect("h");
    let k = ws.stiffness();
    let n = k.nrows();
    let cp = ws.contact_point(0, WheelDirection::Vertical).expect("cp");
    let mut rhs = faer::Mat::<f64>::zeros(n, 1);
    for (d, w) in cp.iter() {
        rhs[(d, 0)] += w;
    }
    let x_static = faer::linalg::solvers::Solve::solve(&k.partial_piv_lu(), &rhs);
    let kinv: f64 = cp.iter().map(|(d, w)| w * x_static[(d, 0)]).sum();
    assert!(
        (h0.re - kinv).abs() / kinv < 1e-6,
        "wheelset static receptance {} vs K⁻¹ {kinv} (tol 1e-6)",
        h0.re
    );
    // Determinism: the same inputs give bit-identical output.
    sys.reset();
    for (k, want) in trace.iter().enumerate().take(500) {
        sys.step(&load, &wl).expect("step");
        let got = sys.rail_motion(0, x).expect("motion").vertical_m;
        assert!(
            got.to_bits() == want.to_bits(),
            "step {k}: {got} != {want} after reset"
        );
    }
    // Non-finite loads and out-of-range positions are typed errors, not panics.
    let nan = [RailLoad {
        rail: 0,
        x_m: x,
        vertical_n: f64::NAN,
        lateral_n: 0.0,
    }];
    assert!(sys.step(&nan, &[]).is_err(), "NaN load rejected");
    assert!(sys.rail_motion(0, -1.0).is_err());
    assert!(sys.rail_motion(2, x).is_err());
    assert!(sys.wheel_motion(5, 0).is_err());
}

/// A harmonic 100 Hz force on rail 0 at a moving-load position between nodes (vertical and
/// lateral at once; dt = 2e-5 s, force sampled at mid-step for the zero-order hold) settles
/// to the response predicted by the track receptance of the same reduced model: complex
/// amplitude error < 1 % (amplitude and phase), at the load point and on the other rail.
#[test]
fn track_harmonic_force_reproduces_receptance() {
    let track = Arc::new(TrackModel::from_preset("bv50-ballasted-metro").expect("track"));
    let dt = 2e-5;
    let mut sys = StructureSystem::new(track.clone(), &[], dt).expect("system");
    let x = track.middle_midspan_x_m() - 0.1;
    let f = 100.0;
    let om = 2.0 * std::f64::consts::PI * f;
    let n_steps = 30_000; // 0.6 s
    let fit_from = n_steps - 5000; // 10 periods
    let pts = [(0usize, x), (1usize, x + 0.3)];
    let mut sums = [[0.0f64; 4]; 2]; // per point: vert sin, vert cos, lat sin, lat cos
    let mut n = 0.0;
    for k in 0..n_steps {
        let s = (om * (k as f64 + 0.5) * dt).sin();
        let load = [RailLoad {
            rail: 0,
            x_m: x,
            vertical_n: 1e4 * s,
            lateral_n: 1e4 * s,
        }];
        sys.step(&load, &[]).expect("step");
        if k >= fit_from {
            let t = (k as f64 + 1.0) * dt;
            for (i, (r, xp)) in pts.iter().enumerate() {
                let m = sys.rail_motion(*r, *xp).expect("m");
                sums[i][0] += m.vertical_m * (om * t).sin();
                sums[i][1] += m.vertical_m * (om * t).cos();
                sums[i][2] += m.lateral_m * (om * t).sin();
                sums[i][3] += m.lateral_m * (om * t).cos();
            }
            n += 1.0;
        }
    }
    let exc = track.rail_point(0, x).expect("p");
    for (i, (r, xp)) in pts.iter().enumerate() {
        let resp = track.rail_point(*r, *xp).expect("p");
        for (j, dir) in [TrackDirection::Vertical, TrackDirection::Lateral]
            .into_iter()
            .enumerate()
        {
            let fit = faer::c64::new(
                2.0 * sums[i][2 * j] / (n * 1e4),
                2.0 * sums[i][2 * j + 1] / (n * 1e4),
            );
            let h = track.receptance(dir, &resp, &exc, f).expect("h");
            let e = (fit - h).norm() / h.norm();
            assert!(
                e < 0.01,
                "rail {r} {dir:?}: stepped {fit} vs receptance {h} (error {e:.4}, tol 1 %)"
            );
        }
    }
}

/// Geometric contact-point shift on the wheel: after `set_contact_geometry` (Δy = 0.02 m,
/// r = 0.39 m) the system's vertical-from-lateral step flexibility at the wheel equals the
/// one computed directly on the shifted contact maps (u_cz gains Δy·θ_x; tolerance 1e-12
/// relative) and differs from the nominal one. Out-of-range offsets are typed errors.
#[test]
fn contact_geometry_moves_the_point() {
    let track = Arc::new(TrackModel::from_preset("bv50-ballasted-metro").expect("track"));
    let ws = Arc::new(WheelsetModel::c20_like().expect("ws"));
    let mut sys = StructureSystem::new(track, std::slice::from_ref(&ws), 1e-5).expect("system");
    let g0 = sys
        .wheel_step_flexibility(
            0,
            (0, WheelDirection::Vertical),
            (0, WheelDirection::Lateral),
        )
        .expect("g");
    sys.set_contact_geometry(0, 0, 0.02, 0.39)
        .expect("geometry");
    let g1 = sys
        .wheel_step_flexibility(
            0,
            (0, WheelDirection::Vertical),
            (0, WheelDirection::Lateral),
        )
        .expect("g");
    let a = ws
        .contact_point_at(0, WheelDirection::Vertical, 0.02, 0.39)
        .expect("p");
    let b = ws
        .contact_point_at(0, WheelDirection::Lateral, 0.02, 0.39)
        .expect("p");
    let st =
        corrugation::engine::fem::modal::ModalStepper::new(ws.modal().clone(), 1e-5).expect("st");
    let want = st.step_flexibility(&a, &b);
    assert!(
        (g1 - want).abs() <= 1e-12 * want.abs(),
        "shifted flexibility {g1} vs {want}"
    );
    assert!(
        (g1 - g0).abs() > 1e-3 * g1.abs().max(g0.abs()),
        "the shift changed nothing: {g0} {g1}"
    );
    assert!(
        sys.set_contact_geometry(0, 0, 0.5, 0.39).is_err(),
        "offset out of range"
    );
}
