//! Archard wear of one contact (issue 2 "must show").

use corrugation::engine::contact::grid::Grid;
use corrugation::engine::contact::hertz::HertzContact;
use corrugation::engine::contact::normal::{Load, NormalSolver};
use corrugation::engine::contact::tangential::TangentialSolver;
use corrugation::engine::contact::wear::{
    WearCoefficient, WearLaw, WearMap, archard_depth, frictional_power_density, worn_volume_m3,
};
use corrugation::engine::contact::{ContactError, Creepage, Friction, Material};

/// Hertz case in full slip (ξ = 0.5, far beyond saturation at µ = 0.3): by hand the Archard
/// integral is V = k/H · ∫ p |ṡ| dA · Δt = k/H · N · (V_roll·ξ) · Δt, because the slip
/// velocity is the rigid one, V_roll·ξ, up to the elastic term ∂u/∂x ~ µp0/G ≈ 3e-3 ≪ ξ.
/// Tolerance 1 % (that elastic term plus the discrete normal force).
#[test]
fn worn_volume_equals_archard_integral_full_slip() {
    let m = Material::STEEL;
    let h = HertzContact::from_curvatures(2.0, 4.0, 50e3, &m).expect("valid");
    let grid = Grid::centred(24, 24, 1.1 * h.a_m, 1.1 * h.b_m).expect("grid");
    let gap = grid.quadratic_gap(h.a1_per_m, h.b1_per_m);
    let n = NormalSolver::plan(&grid, &m)
        .expect("plan")
        .solve(&gap, Load::Force(50e3))
        .expect("normal");
    let mut ts = TangentialSolver::plan(&grid, &m).expect("plan");
    let (xi, speed) = (0.5, 10.0);
    let c = Creepage {
        longitudinal: xi,
        lateral: 0.0,
        spin_per_m: 0.0,
    };
    let t = ts
        .steady(&n.pressure_pa, &c, &Friction::Constant(0.3), speed)
        .expect("steady");
    assert!(
        t.slip_fraction > 0.99,
        "full slip expected, slip fraction {}",
        t.slip_fraction
    );
    let law = WearLaw {
        coefficient: WearCoefficient::Constant(1e-4),
        hardness_pa: 2.55e9,
    };
    let dt = 1e-3;
    let mut depth = vec![0.0; grid.len()];
    archard_depth(&n.pressure_pa, &t.slip_velocity_m_s, dt, &law, &mut depth).expect("wear");
    let ours = worn_volume_m3(&depth, grid.element_area_m2());
    let by_hand = 1e-4 / 2.55e9 * 50e3 * speed * xi * dt;
    assert!(
        (ours / by_hand - 1.0).abs() < 0.01,
        "worn volume {ours:e} m³ vs Archard by hand {by_hand:e} (1 %)"
    );
    // Frictional power equals µ N |ṡ| in full slip (same 1 %).
    let mut power = vec![0.0; grid.len()];
    frictional_power_density(&t.traction_pa, &t.slip_velocity_m_s, &mut power).expect("power");
    let total: f64 = power.iter().sum::<f64>() * grid.element_area_m2();
    let expected = 0.3 * 50e3 * speed * xi;
    assert!(
        (total / expected - 1.0).abs() < 0.01,
        "frictional power {total} W vs µN·V·ξ {expected} (1 %)"
    );
}

/// The wear map picks Jendel's regions; bad input is a typed error.
#[test]
fn wear_map_regions_and_errors() {
    let map = WearMap::jendel_2002();
    let hb = 2.55e9;
    assert_eq!(map.k(1e9, 0.1, hb), map.k_mild_low);
    assert_eq!(map.k(1e9, 0.5, hb), map.k_severe);
    assert_eq!(map.k(1e9, 1.0, hb), map.k_mild_high);
    assert_eq!(map.k(2.2e9, 0.1, hb), map.k_seizure);
    let law = WearLaw {
        coefficient: WearCoefficient::Map(map),
        hardness_pa: -1.0,
    };
    let mut d = vec![0.0; 2];
    assert!(matches!(
        archard_depth(&[1.0, 1.0], &[[0.0; 2]; 2], 1.0, &law, &mut d),
        Err(ContactError::OutOfRange {
            field: "wear.hardness_pa",
            ..
        })
    ));
    let law = WearLaw {
        coefficient: WearCoefficient::Constant(1e-4),
        hardness_pa: hb,
    };
    assert!(matches!(
        archard_depth(&[1.0], &[[0.0; 2]; 2], 1.0, &law, &mut d),
        Err(ContactError::LengthMismatch { .. })
    ));
}
