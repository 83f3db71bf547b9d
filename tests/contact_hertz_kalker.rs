//! Hertz and Kalker reference values (issue 2 "must show"): published-tables.md §2.1, §2.2.

use corrugation::engine::contact::hertz::{
    HertzContact, HertzSpring, coefficients_from_curvature_ratio,
};
use corrugation::engine::contact::kalker::creep_coefficients;
use corrugation::engine::contact::{ContactError, Material};

/// published-tables.md §2.2 table: θ°, m, n, r (4–5 significant figures printed).
const HERTZ_TABLE: [(f64, f64, f64, f64); 25] = [
    (0.5, 60.969, 0.1022, 0.0812),
    (1.0, 36.932, 0.1313, 0.1211),
    (2.0, 22.243, 0.1692, 0.1793),
    (3.0, 16.478, 0.1966, 0.2247),
    (4.0, 13.293, 0.2189, 0.2631),
    (5.0, 11.238, 0.2381, 0.2969),
    (6.0, 9.788, 0.2552, 0.3274),
    (8.0, 7.856, 0.2851, 0.3812),
    (10.0, 6.612, 0.3110, 0.4280),
    (15.0, 4.808, 0.3657, 0.5253),
    (20.0, 3.816, 0.4121, 0.6038),
    (25.0, 3.179, 0.4540, 0.6698),
    (30.0, 2.731, 0.4931, 0.7263),
    (35.0, 2.396, 0.5306, 0.7752),
    (40.0, 2.136, 0.5673, 0.8177),
    (45.0, 1.927, 0.6038, 0.8547),
    (50.0, 1.754, 0.6407, 0.8867),
    (55.0, 1.609, 0.6783, 0.9143),
    (60.0, 1.486, 0.7171, 0.9376),
    (65.0, 1.379, 0.7575, 0.9570),
    (70.0, 1.285, 0.7999, 0.9726),
    (75.0, 1.202, 0.8448, 0.9847),
    (80.0, 1.128, 0.8927, 0.9932),
    (85.0, 1.061, 0.9442, 0.9983),
    (90.0, 1.000, 1.0000, 1.0000),
];

/// Reference: published-tables.md §2.2 (AGM + bisection to 1e-12, printed to 4–5 digits).
/// Tolerance: half a unit of the last printed digit (5e-4 relative covers m to 3 decimals).
#[test]
fn hertz_m_n_r_at_tabulated_angles() {
    for (theta_deg, m, n, r) in HERTZ_TABLE {
        let cos_t = theta_deg.to_radians().cos();
        // cos θ = (B−A)/(A+B)  =>  A/B = (1 − cos θ)/(1 + cos θ).
        let ratio = (1.0 - cos_t) / (1.0 + cos_t);
        let c = coefficients_from_curvature_ratio(ratio);
        for (name, ours, refv, tol) in [
            ("m", c.m, m, 6e-4),
            ("n", c.n, n, 6e-4),
            ("r", c.r, r, 6e-4),
        ] {
            assert!(
                (ours - refv).abs() <= tol * refv.abs() + 5e-5,
                "θ = {theta_deg}°: {name} = {ours}, table {refv} (§2.2, tol {tol} rel)"
            );
        }
    }
}

/// Reference: CONTACT `fastsim.ref_out` case 1 (published-tables.md §2.2): a = 8, b = 4 mm,
/// Fn = 82 kN, G = 82 GPa, ν = 0.28 → A1 = 0.8464e-3 /mm, B1 = 2.406e-3 /mm,
/// approach 0.09266 mm, p_max 1223 MPa. Tolerance 0.1 % (CONTACT prints 4 digits).
#[test]
fn hertz_contact_fastsim_case1() {
    let h = HertzContact::from_semi_axes(8e-3, 4e-3, 82e3, &Material::STEEL).expect("valid");
    let close = |x: f64, r: f64, tol: f64| (x - r).abs() <= tol * r.abs();
    assert!(
        close(h.a1_per_m, 0.8464, 1e-3),
        "A1 = {} /m, ref 0.8464 (0.1 %)",
        h.a1_per_m
    );
    assert!(
        close(h.b1_per_m, 2.406, 1e-3),
        "B1 = {} /m, ref 2.406 (0.1 %)",
        h.b1_per_m
    );
    assert!(
        close(h.approach_m, 0.09266e-3, 1e-3),
        "δ = {} m, ref 9.266e-5 (0.1 %)",
        h.approach_m
    );
    assert!(
        close(h.p_max_pa, 1223e6, 1e-3),
        "p_max = {} Pa, ref 1223 MPa (0.1 %)",
        h.p_max_pa
    );
    // And back: from the curvatures the same ellipse (round trip to 1e-9).
    let h2 = HertzContact::from_curvatures(h.a1_per_m, h.b1_per_m, 82e3, &Material::STEEL)
        .expect("valid");
    assert!(
        close(h2.a_m, 8e-3, 1e-9) && close(h2.b_m, 4e-3, 1e-9),
        "round trip {h2:?}"
    );
}

/// Reference: CONTACT `tractcurv.ref_out` case 1 (published-tables.md §2.2): A1 = 0.0008 /mm,
/// a/b = 0.5, Fn = 106.7 kN → B1 = 0.2814e-3 /mm (independent check 0.28126e-3), a = 6.304,
/// b = 12.61 mm, approach 0.07651 mm, p_max 640.7 MPa (check 640.9). Tolerance 0.1 %.
#[test]
fn hertz_contact_tractcurv_case1() {
    let h = HertzContact::from_a1_and_ratio(0.8, 0.5, 106.7e3, &Material::STEEL).expect("valid");
    let close = |x: f64, r: f64, tol: f64| (x - r).abs() <= tol * r.abs();
    assert!(
        close(h.b1_per_m, 0.28126, 1e-3),
        "B1 = {} /m, ref 0.2813 (0.1 %)",
        h.b1_per_m
    );
    assert!(
        close(h.a_m, 6.304e-3, 1e-3),
        "a = {} m, ref 6.304 mm (0.1 %)",
        h.a_m
    );
    assert!(
        close(h.b_m, 12.61e-3, 1e-3),
        "b = {} m, ref 12.61 mm (0.1 %)",
        h.b_m
    );
    assert!(
        close(h.approach_m, 0.07651e-3, 1e-3),
        "δ = {} m, ref 0.07651 mm (0.1 %)",
        h.approach_m
    );
    assert!(
        close(h.p_max_pa, 640.8e6, 1e-3),
        "p_max = {} Pa, ref 640.7–640.9 MPa (0.1 %)",
        h.p_max_pa
    );
    let s = HertzSpring::new(h.a1_per_m, h.b1_per_m, &Material::STEEL).expect("valid");
    assert!(
        close(s.force_n(h.approach_m), 106.7e3, 1e-9),
        "P = C_h δ^1.5 reproduces the load"
    );
}

/// Kalker Table E.3 nodes (published-tables.md §2.1), a few per case; at ν = 0, 0.25, 0.5 the
/// interpolation must return the node value exactly (to rounding, 1e-12 relative).
#[test]
fn kalker_table_nodes_exact() {
    // (a/b, ν, C11, C22, C23)
    let nodes = [
        (0.1, 0.0, 2.51, 2.51, 0.334),
        (0.5, 0.25, 3.62, 3.01, 0.929),
        (1.0, 0.5, 5.20, 3.98, 1.63),
        (0.3, 0.5, 4.80, 2.81, 0.889),
        (1.0 / 0.1, 0.25, 11.7, 12.8, 14.6),
        (1.0 / 0.5, 0.0, 4.37, 4.37, 2.35),
        (1.0 / 0.8, 0.5, 5.42, 4.39, 1.94),
        (1.0 / 0.3, 0.25, 6.34, 6.40, 4.32),
    ];
    for (ab, nu, c11, c22, c23) in nodes {
        let k = creep_coefficients(ab, nu).expect("valid");
        for (name, ours, refv) in [
            ("C11", k.c11, c11),
            ("C22", k.c22, c22),
            ("C23", k.c23, c23),
        ] {
            assert!(
                (ours - refv).abs() <= 1e-12 * refv,
                "{name}(a/b={ab}, ν={nu}) = {ours}, Table E.3 {refv} (exact node)"
            );
        }
    }
}

/// published-tables.md §2.1 "Interpolated values at ν = 0.28" row, printed to 3 decimals:
/// tolerance 6e-4 absolute (half a unit of the last digit plus rounding).
#[test]
fn kalker_nu_028_interpolated_row() {
    let ab = [0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0, 1.25, 2.0, 3.0, 5.0];
    let c11 = [
        3.496, 3.561, 3.648, 3.734, 3.833, 4.019, 4.226, 4.465, 5.204, 6.188, 7.892,
    ];
    let c22 = [
        2.634, 2.758, 2.892, 3.026, 3.160, 3.438, 3.705, 4.035, 4.971, 6.200, 8.308,
    ];
    let c23 = [
        0.622, 0.731, 0.838, 0.943, 1.045, 1.266, 1.488, 1.772, 2.657, 4.025, 6.759,
    ];
    for i in 0..ab.len() {
        let k = creep_coefficients(ab[i], 0.28).expect("valid");
        for (name, ours, refv) in [
            ("C11", k.c11, c11[i]),
            ("C22", k.c22, c22[i]),
            ("C23", k.c23, c23[i]),
        ] {
            assert!(
                (ours - refv).abs() <= 6e-4,
                "{name}(a/b={}, ν=0.28) = {ours:.4}, §2.1 row {refv} (tol 6e-4)",
                ab[i]
            );
        }
    }
}

/// Slender ellipses use the asymptotes (g < 0.1); they must join the table at g = 0.1 to
/// within the table's own accuracy (a few %), and grow without bound as g → 0.
#[test]
fn kalker_asymptotes_join_table() {
    let at_table = creep_coefficients(0.1, 0.25).expect("valid");
    let asym = creep_coefficients(0.0999, 0.25).expect("valid");
    assert!(
        (asym.c11 - at_table.c11).abs() / at_table.c11 < 0.05,
        "{asym:?} vs {at_table:?}"
    );
    let slender = creep_coefficients(1.0 / 0.0999, 0.25).expect("valid");
    let table = creep_coefficients(10.0, 0.25).expect("valid");
    assert!(
        (slender.c11 - table.c11).abs() / table.c11 < 0.05,
        "{slender:?} vs {table:?}"
    );
    assert!(creep_coefficients(1.0 / 0.01, 0.25).expect("valid").c11 > 50.0);
}

/// Bad input returns a typed error naming the field.
#[test]
fn bad_input_is_typed_error() {
    let m = Material::STEEL;
    assert!(matches!(
        HertzContact::from_curvatures(0.8, 0.3, -1.0, &m),
        Err(ContactError::OutOfRange {
            field: "normal_force_n",
            ..
        })
    ));
    assert!(matches!(
        HertzContact::from_curvatures(0.0, 0.3, 1e4, &m),
        Err(ContactError::OutOfRange {
            field: "a1_per_m",
            ..
        })
    ));
    assert!(matches!(
        HertzContact::from_curvatures(0.8, f64::NAN, 1e4, &m),
        Err(ContactError::NotFinite {
            field: "b1_per_m",
            ..
        })
    ));
    assert!(matches!(
        creep_coefficients(0.5, 0.7),
        Err(ContactError::OutOfRange {
            field: "poisson",
            ..
        })
    ));
}

/// Every node of Kalker's Table E.3 as printed in published-tables.md §2.1 (both cases, all
/// three ν columns, C11/C22/C23), parsed from the reference file: the interpolation must
/// return the printed value at each node (1e-12 relative).
#[test]
fn kalker_all_table_nodes_from_reference_file() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/reference/published-tables.md");
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let start = text
        .find("**Case a ≤ b (g = a/b):**")
        .expect("case a<=b table");
    let mid = text
        .find("**Case a > b (g = b/a):**")
        .expect("case a>b table");
    let end = text
        .find("CONTACT's interpolation rule")
        .expect("end of tables");
    let mut count = 0;
    for (section, a_le_b) in [(&text[start..mid], true), (&text[mid..end], false)] {
        for line in section.lines() {
            let cells: Vec<&str> = line
                .split('|')
                .map(str::trim)
                .filter(|c| !c.is_empty())
                .collect();
            if cells.len() != 10 {
                continue;
            }
            let Ok(g) = cells[0].parse::<f64>() else {
                continue;
            };
            let vals: Vec<f64> = cells[1..]
                .iter()
                .map(|c| c.parse().expect("number"))
                .collect();
            let ab = if a_le_b { g } else { 1.0 / g };
            for (col, nu) in [0.0, 0.25, 0.5].into_iter().enumerate() {
                let k = creep_coefficients(ab, nu).expect("valid");
                for (name, ours, refv) in [
                    ("C11", k.c11, vals[col]),
                    ("C22", k.c22, vals[3 + col]),
                    ("C23", k.c23, vals[6 + col]),
                ] {
                    assert!(
                        (ours - refv).abs() <= 1e-12 * refv,
                        "{name}(g={g}, a≤b={a_le_b}, ν={nu}) = {ours}, Table E.3 {refv}"
                    );
                    count += 1;
                }
            }
        }
    }
    assert_eq!(count, 2 * 10 * 3 * 3, "all 180 nodes checked");
}
