//! Creep laws on the Hertz ellipse: Kalker linear limit, FASTSIM creep curve, Polach.
//! References: published-tables.md §2.3 (CONTACT reference outputs).

use corrugation::engine::contact::fastsim::{self, FastsimOptions, TractionBound};
use corrugation::engine::contact::hertz::HertzContact;
use corrugation::engine::contact::kalker::linear_forces;
use corrugation::engine::contact::{ContactError, Creepage, Friction, Material, polach};

fn tractcurv() -> HertzContact {
    // tractcurv case 1: A1 = 0.0008 /mm, a/b = 0.5, Fn = 106.7 kN (published-tables.md §2.2).
    HertzContact::from_a1_and_ratio(0.8, 0.5, 106.7e3, &Material::STEEL).expect("valid")
}

fn long(xi: f64) -> Creepage {
    Creepage {
        longitudinal: xi,
        lateral: 0.0,
        spin_per_m: 0.0,
    }
}

/// §2.3(b): Kalker linear theory G·ab·C11·ξ = 243.4 N at ξ = 1e-5 (tractcurv geometry);
/// FASTSIM and Polach must reproduce it (they are built on the same C11) to 0.5 %.
#[test]
fn linear_limit_tractcurv() {
    let h = tractcurv();
    let m = Material::STEEL;
    let c = long(1e-5);
    let lin = linear_forces(h.a_m, h.b_m, &m, &c).expect("valid");
    assert!(
        (lin.fx_n + 243.4).abs() < 0.5,
        "Kalker linear fx = {} N, ref −243.4 N",
        lin.fx_n
    );
    let mu = Friction::Constant(0.33);
    let p = polach::creep_forces(&h, &m, &c, &mu, 10.0).expect("valid");
    assert!(
        (p.fx_n / lin.fx_n - 1.0).abs() < 5e-3,
        "Polach fx = {} vs linear {} (0.5 %)",
        p.fx_n,
        lin.fx_n
    );
    let opts = FastsimOptions {
        nx: 40,
        ny: 40,
        bound: TractionBound::Parabolic,
    };
    let f = fastsim::solve(&h, &m, &c, &mu, 10.0, &opts).expect("valid");
    assert!(
        (f.forces.fx_n / lin.fx_n - 1.0).abs() < 5e-3,
        "FASTSIM fx = {} vs linear {} (0.5 %)",
        f.forces.fx_n,
        lin.fx_n
    );
}

/// §2.3(c) curve 3: FASTSIM with parabolic bound, µ = 0.33, −Fx/(µFn) versus ξ. CONTACT's
/// FASTSIM discretisation differs from ours (its grid is rectangular, ours is per strip), so
/// the tolerance is 3 % of µFn.
#[test]
fn tractcurv_fastsim_parabolic_curve3() {
    let table = [
        (1e-5, 0.007126),
        (4e-4, 0.2577),
        (8e-4, 0.4653),
        (1.2e-3, 0.6281),
        (1.6e-3, 0.7521),
        (2.0e-3, 0.8433),
        (2.4e-3, 0.9075),
        (2.8e-3, 0.9505),
        (3.2e-3, 0.9770),
        (4.0e-3, 0.9978),
        (4.8e-3, 1.000),
    ];
    let h = tractcurv();
    let mu = 0.33;
    let opts = FastsimOptions {
        nx: 40,
        ny: 40,
        bound: TractionBound::Parabolic,
    };
    for (xi, refv) in table {
        let f = fastsim::solve(
            &h,
            &Material::STEEL,
            &long(xi),
            &Friction::Constant(mu),
            10.0,
            &opts,
        )
        .expect("valid");
        let ours = -f.forces.fx_n / (mu * h.normal_force_n);
        assert!(
            (ours - refv).abs() < 0.03,
            "ξ = {xi}: FASTSIM −Fx/µFn = {ours:.4}, CONTACT curve 3 {refv} (tol 0.03)"
        );
    }
}

/// §2.3(d): spin + lateral, a = 8, b = 4 mm, Fn = 82 kN, µ = 0.3, η = −6.25e-4,
/// φ = 6.25e-4 /mm, CONTACT FASTSIM reference values:
/// parabolic bound 200×200 Fy/µFn = −0.6359, Mz = −3.798e4 N·mm (its 40×40 grid, −0.6118, is
/// not yet grid-converged; our per-strip grid converges faster: −0.651 at 40×40, −0.648 at
/// 200×200); elliptic bound 40×40 −0.6016, −4.829e4 N·mm. CONTACT blends its flexibilities
/// (§2.3(d) caveat), we use the textbook ones: tolerance 3 % on Fy, 10 % on Mz.
#[test]
fn fastsim_spin_lateral_case() {
    let m = Material::STEEL;
    let h = HertzContact::from_semi_axes(8e-3, 4e-3, 82e3, &m).expect("valid");
    let c = Creepage {
        longitudinal: 0.0,
        lateral: -6.25e-4,
        spin_per_m: 0.625,
    };
    let mu = Friction::Constant(0.3);
    for (bound, fy_ref, mz_ref) in [
        (TractionBound::Parabolic, -0.6359, -3.798e1),
        (TractionBound::Elliptic, -0.6016, -4.829e1),
    ] {
        let opts = FastsimOptions {
            nx: 40,
            ny: 40,
            bound,
        };
        let f = fastsim::solve(&h, &m, &c, &mu, 30.0, &opts).expect("valid");
        let fy = f.forces.fy_n / (0.3 * 82e3);
        assert!(
            (fy - fy_ref).abs() < 0.03 * fy_ref.abs(),
            "{bound:?}: Fy/µFn = {fy:.4}, ref {fy_ref} (3 %)"
        );
        let mz = f.forces.mz_nm;
        assert!(
            (mz - mz_ref).abs() < 0.10 * mz_ref.abs(),
            "{bound:?}: Mz = {mz:.3} N·m, ref {mz_ref} (10 %)"
        );
    }
    // Polach's closed form has no CONTACT counterpart; its spin term is coarse at large spin
    // (φa = 5e-3 ≫ |η| here). Measured −0.635 (smoothed eq. 14; −0.647 unsmoothed) against
    // the half-space −0.6074: bound at 6 % so that a regression in the spin term is caught.
    let p = polach::creep_forces(&h, &m, &c, &mu, 30.0).expect("valid");
    let fy = p.fy_n / (0.3 * 82e3);
    assert!(
        (fy + 0.6074).abs() < 0.06 * 0.6074,
        "Polach Fy/µFn = {fy:.4}, CONTACT −0.6074 (6 %)"
    );
}

/// Polach's spin correction (eq. 14) switches at η = −φa/2; the smoothed form (polach.rs
/// module doc) must have a continuous slope there: on the fastsim geometry (a = 8, b = 4 mm,
/// 82 kN, µ = 0.3, φ = 0.625 /m) the one-sided slopes ∂Fy/∂η at the switch (step 1e-3·φa)
/// agree within 2 % (eq. 14 as printed: factor ≈ 2.5), and Fy stays within 0.08 µFn of
/// FASTSIM (elliptic bound, 40×40) for η ∈ [−φa/8, φa/2] (measured ≤ 0.07). Outside that
/// band Polach's law departs from FASTSIM by up to 0.4 µFn (η = −φa: +0.22 against +0.62;
/// η = φa: −0.85 against −0.96): documented in the module doc, not hidden by the tolerance.
#[test]
fn polach_spin_switch_is_smooth() {
    let m = Material::STEEL;
    let h = HertzContact::from_semi_axes(8e-3, 4e-3, 82e3, &m).expect("valid");
    let mu = Friction::Constant(0.3);
    let phi = 0.625;
    let pa = phi * h.a_m;
    let fy = |eta: f64| -> f64 {
        let c = Creepage {
            longitudinal: 0.0,
            lateral: eta,
            spin_per_m: phi,
        };
        polach::creep_forces(&h, &m, &c, &mu, 30.0)
            .expect("valid")
            .fy_n
            / (0.3 * 82e3)
    };
    let (e0, d) = (-0.5 * pa, 1e-3 * pa);
    let left = (fy(e0) - fy(e0 - d)) / d;
    let right = (fy(e0 + d) - fy(e0)) / d;
    assert!(
        (left / right - 1.0).abs() < 0.02,
        "slopes at η = −φa/2: left {left:.4e}, right {right:.4e} (2 %)"
    );
    let opts = FastsimOptions {
        nx: 40,
        ny: 40,
        bound: TractionBound::Elliptic,
    };
    for i in -1..=4 {
        let eta = pa * i as f64 / 8.0;
        let c = Creepage {
            longitudinal: 0.0,
            lateral: eta,
            spin_per_m: phi,
        };
        let f = fastsim::solve(&h, &m, &c, &mu, 30.0, &opts).expect("valid");
        let fs = f.forces.fy_n / (0.3 * 82e3);
        let ours = fy(eta);
        assert!(
            (ours - fs).abs() < 0.08,
            "η = {:.3} φa: Polach {ours:.4}, FASTSIM {fs:.4} (0.08 µFn)",
            i as f64 / 8.0
        );
    }
}

/// Saturation: at large creepage both laws approach µFn (Coulomb), and with falling friction
/// the force falls below µ_static·Fn.
#[test]
fn saturation_and_falling_friction() {
    let h = tractcurv();
    let m = Material::STEEL;
    let c = long(0.05);
    let p = polach::creep_forces(&h, &m, &c, &Friction::Constant(0.33), 10.0).expect("valid");
    let r = -p.fx_n / (0.33 * h.normal_force_n);
    assert!(
        r > 0.95 && r <= 1.0,
        "Polach saturated ratio {r} (expect (0.95, 1])"
    );
    let fall = Friction::from_contact_exponential(0.14, 0.19, 1.25);
    let p2 = polach::creep_forces(&h, &m, &c, &fall, 10.0).expect("valid");
    let expected_mu = fall.mu_at(0.05 * 10.0);
    let r2 = -p2.fx_n / h.normal_force_n;
    assert!(
        r2 < 0.33 && (r2 / expected_mu) > 0.95,
        "falling friction: Fx/Fn = {r2}, µ(w) = {expected_mu}"
    );
}

/// Bad input is a typed error.
#[test]
fn creep_bad_input() {
    let h = tractcurv();
    let m = Material::STEEL;
    let mu = Friction::Constant(0.3);
    assert!(matches!(
        polach::creep_forces(&h, &m, &long(f64::NAN), &mu, 10.0),
        Err(ContactError::NotFinite {
            field: "creepage.longitudinal",
            ..
        })
    ));
    assert!(matches!(
        polach::creep_forces(&h, &m, &long(1e-3), &Friction::Constant(-0.1), 10.0),
        Err(ContactError::OutOfRange {
            field: "friction.mu",
            ..
        })
    ));
    let opts = FastsimOptions {
        nx: 0,
        ny: 40,
        bound: TractionBound::Elliptic,
    };
    assert!(matches!(
        fastsim::solve(&h, &m, &long(1e-3), &mu, 10.0, &opts),
        Err(ContactError::GridSize {
            field: "grid.nx",
            ..
        })
    ));
}

/// The strip variant on a grid with the non-Hertzian normal solution of an elliptic gap
/// reproduces elliptic FASTSIM (elliptic bound) within 3 % of µFn over the tractcurv
/// curve-3 creepages, i.e. it is the same theory on a non-elliptic-capable patch.
#[test]
fn fastsim_strip_variant_matches_elliptic_on_hertz_patch() {
    use corrugation::engine::contact::grid::Grid;
    use corrugation::engine::contact::normal::{Load, NormalSolver};
    let h = tractcurv();
    let m = Material::STEEL;
    let grid = Grid::centred(40, 40, 1.05 * h.a_m, 1.05 * h.b_m).expect("grid");
    let gap = grid.quadratic_gap(h.a1_per_m, h.b1_per_m);
    let p = NormalSolver::plan(&grid, &m)
        .expect("plan")
        .solve(&gap, Load::Force(h.normal_force_n))
        .expect("normal");
    let mu = Friction::Constant(0.33);
    for xi in [1e-5, 4e-4, 1.2e-3, 2.4e-3, 4.8e-3] {
        let strip =
            fastsim::solve_on_grid(&grid, &p.pressure_pa, &m, &long(xi), &mu, 10.0).expect("strip");
        let opts = FastsimOptions {
            nx: 40,
            ny: 40,
            bound: TractionBound::Elliptic,
        };
        let ell = fastsim::solve(&h, &m, &long(xi), &mu, 10.0, &opts).expect("fastsim");
        let (s, e) = (
            strip.forces.fx_n / (0.33 * h.normal_force_n),
            ell.forces.fx_n / (0.33 * h.normal_force_n),
        );
        assert!(
            (s - e).abs() < 0.03,
            "ξ = {xi}: strip {s:.4} vs elliptic FASTSIM {e:.4} (0.03)"
        );
    }
}
