//! Element matrices: the two-node Rayleigh–Timoshenko beam element in one bending plane
//! (DOFs w1, θ1, w2, θ2 with θ the cross-section rotation, θ = dw/dx in the Euler–Bernoulli
//! limit) and the two-node bar element (axial or torsion).
//!
//! Source: the interdependent interpolation element (IIE) of Friedman & Kosmatka,
//! "An improved two-node Timoshenko beam finite element", Computers & Structures 47 (1993)
//! 473–481, eqs. (20) stiffness, (24) translational and (25) rotary mass; shear parameter
//! Φ = 12 EI / (κ G A L²). With Φ = 0 and no rotary inertia the element is the classical
//! Hermite Euler–Bernoulli element (Przemieniecki 1968, ch. 11).
//!
//! Owns: 4×4 and 2×2 element matrices and the displacement shape functions. Must not:
//! assemble, or know what structure the element belongs to.

use super::{FemError, check_range};

/// Section and material of a beam in one bending plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeamSection {
    /// Young's modulus E in Pa.
    pub youngs_pa: f64,
    /// Shear modulus G in Pa.
    pub shear_pa: f64,
    /// Density ρ in kg/m³.
    pub density_kg_m3: f64,
    /// Cross-section area A in m².
    pub area_m2: f64,
    /// Second moment of area about the bending axis, in m⁴.
    pub inertia_m4: f64,
    /// Timoshenko shear coefficient κ; `f64::INFINITY` makes shear rigid (Euler–Bernoulli).
    pub shear_coefficient: f64,
    /// Include rotary inertia ρI (Rayleigh term). Off + rigid shear = Euler–Bernoulli.
    pub rotary_inertia: bool,
}

impl BeamSection {
    /// Validates the section: all moduli and geometry positive and finite, κ in (0, 10] or ∞.
    pub fn validate(&self) -> Result<(), FemError> {
        check_range("youngs_pa", self.youngs_pa, 1e6, 1e13)?;
        check_range("shear_pa", self.shear_pa, 1e6, 1e13)?;
        check_range("density_kg_m3", self.density_kg_m3, 1.0, 1e5)?;
        check_range("area_m2", self.area_m2, 1e-8, 10.0)?;
        check_range("inertia_m4", self.inertia_m4, 1e-14, 10.0)?;
        if self.shear_coefficient != f64::INFINITY {
            check_range("shear_coefficient", self.shear_coefficient, 1e-3, 10.0)?;
        }
        Ok(())
    }

    /// Mass per length ρA in kg/m.
    pub fn mass_per_m(&self) -> f64 {
        self.density_kg_m3 * self.area_m2
    }

    /// Shear parameter Φ = 12 EI / (κ G A L²) for element length `len_m` (0 if shear rigid).
    pub fn phi(&self, len_m: f64) -> f64 {
        if self.shear_coefficient.is_infinite() {
            0.0
        } else {
            12.0 * self.youngs_pa * self.inertia_m4
                / (self.shear_coefficient * self.shear_pa * self.area_m2 * len_m * len_m)
        }
    }
}

/// Timoshenko element stiffness (Friedman & Kosmatka 1993, eq. 20).
pub fn timoshenko_stiffness(s: &BeamSection, l: f64) -> [[f64; 4]; 4] {
    let phi = s.phi(l);
    let c = s.youngs_pa * s.inertia_m4 / ((1.0 + phi) * l * l * l);
    let l2 = l * l;
    [
        [12.0 * c, 6.0 * l * c, -12.0 * c, 6.0 * l * c],
        [
            6.0 * l * c,
            (4.0 + phi) * l2 * c,
            -6.0 * l * c,
            (2.0 - phi) * l2 * c,
        ],
        [-12.0 * c, -6.0 * l * c, 12.0 * c, -6.0 * l * c],
        [
            6.0 * l * c,
            (2.0 - phi) * l2 * c,
            -6.0 * l * c,
            (4.0 + phi) * l2 * c,
        ],
    ]
}

/// The translational consistent "mass" shape integral ∫ Nwᵀ Nw dx of the IIE element times
/// `per_m` (ρA for mass, k_f for a Winkler foundation, c_f for its damping);
/// Friedman & Kosmatka 1993, eq. 24.
pub fn timoshenko_translational(phi: f64, l: f64, per_m: f64) -> [[f64; 4]; 4] {
    let c = per_m * l / ((1.0 + phi) * (1.0 + phi));
    let p2 = phi * phi;
    let m11 = 13.0 / 35.0 + 7.0 * phi / 10.0 + p2 / 3.0;
    let m12 = (11.0 / 210.0 + 11.0 * phi / 120.0 + p2 / 24.0) * l;
    let m13 = 9.0 / 70.0 + 3.0 * phi / 10.0 + p2 / 6.0;
    let m14 = -(13.0 / 420.0 + 3.0 * phi / 40.0 + p2 / 24.0) * l;
    let m22 = (1.0 / 105.0 + phi / 60.0 + p2 / 120.0) * l * l;
    let m24 = -(1.0 / 140.0 + phi / 60.0 + p2 / 120.0) * l * l;
    [
        [m11 * c, m12 * c, m13 * c, m14 * c],
        [m12 * c, m22 * c, -m14 * c, m24 * c],
        [m13 * c, -m14 * c, m11 * c, -m12 * c],
        [m14 * c, m24 * c, -m12 * c, m22 * c],
    ]
}

/// Rotary-inertia mass of the IIE element (Friedman & Kosmatka 1993, eq. 25), ρI per length.
pub fn timoshenko_rotary(phi: f64, l: f64, rho_i: f64) -> [[f64; 4]; 4] {
    let c = rho_i / ((1.0 + phi) * (1.0 + phi) * l);
    let a = (0.1 - phi / 2.0) * l;
    let r22 = (2.0 / 15.0 + phi / 6.0 + phi * phi / 3.0) * l * l;
    let r24 = (-1.0 / 30.0 - phi / 6.0 + phi * phi / 6.0) * l * l;
    [
        [1.2 * c, a * c, -1.2 * c, a * c],
        [a * c, r22 * c, -a * c, r24 * c],
        [-1.2 * c, -a * c, 1.2 * c, -a * c],
        [a * c, r24 * c, -a * c, r22 * c],
    ]
}

/// Consistent mass of the Timoshenko element: translational plus (optionally) rotary.
pub fn timoshenko_mass(s: &BeamSection, l: f64) -> [[f64; 4]; 4] {
    let phi = s.phi(l);
    let mut m = timoshenko_translational(phi, l, s.mass_per_m());
    if s.rotary_inertia {
        let r = timoshenko_rotary(phi, l, s.density_kg_m3 * s.inertia_m4);
        for i in 0..4 {
            for j in 0..4 {
                m[i][j] += r[i][j];
            }
        }
    }
    m
}

/// Displacement shape functions of the IIE element at ξ = x/L ∈ [0, 1]:
/// w(ξ) = N1 w1 + N2 θ1 + N3 w2 + N4 θ2 (Friedman & Kosmatka 1993, eq. 14).
pub fn timoshenko_shape(phi: f64, l: f64, xi: f64) -> [f64; 4] {
    let d = 1.0 / (1.0 + phi);
    let x2 = xi * xi;
    let x3 = x2 * xi;
    [
        d * (2.0 * x3 - 3.0 * x2 - phi * xi + 1.0 + phi),
        d * l * (x3 - (2.0 + phi / 2.0) * x2 + (1.0 + phi / 2.0) * xi),
        d * (-2.0 * x3 + 3.0 * x2 + phi * xi),
        d * l * (x3 - (1.0 - phi / 2.0) * x2 - (phi / 2.0) * xi),
    ]
}

/// Two-node bar (axial: stiffness EA, mass ρA; torsion: GJ, ρI_p), linear shape functions.
/// Returns (stiffness, consistent mass).
pub fn bar(stiffness_n: f64, mass_per_m: f64, l: f64) -> ([[f64; 2]; 2], [[f64; 2]; 2]) {
    let k = stiffness_n / l;
    let m = mass_per_m * l / 6.0;
    ([[k, -k], [-k, k]], [[2.0 * m, m], [m, 2.0 * m]])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn section() -> BeamSection {
        BeamSection {
            youngs_pa: 210e9,
            shear_pa: 81e9,
            density_kg_m3: 7850.0,
            area_m2: 76.7e-4,
            inertia_m4: 3038.3e-8,
            shear_coefficient: 0.4,
            rotary_inertia: true,
        }
    }

    /// Rigid-body translation carries the full element mass ρAL (mass conservation), and
    /// rigid translation produces no elastic force. Tolerance 1e-12 relative.
    #[test]
    fn element_mass_and_rigid_body() {
        let s = section();
        let l = 0.15;
        let m = timoshenko_mass(&s, l);
        let k = timoshenko_stiffness(&s, l);
        let t = [1.0, 0.0, 1.0, 0.0];
        let mut mass = 0.0;
        for i in 0..4 {
            let mut f = 0.0;
            for j in 0..4 {
                mass += t[i] * m[i][j] * t[j];
                f += k[i][j] * t[j];
            }
            assert!(f.abs() < 1e-6, "rigid translation gives force {f}");
        }
        let rel = (mass - s.mass_per_m() * l).abs() / (s.mass_per_m() * l);
        assert!(rel < 1e-12, "element mass error {rel} (tol 1e-12)");
    }

    /// Shape functions interpolate the nodal values (partition of unity at ξ = 0, 1).
    #[test]
    fn shape_functions_interpolate() {
        let phi = section().phi(0.1);
        let n0 = timoshenko_shape(phi, 0.1, 0.0);
        let n1 = timoshenko_shape(phi, 0.1, 1.0);
        assert!((n0[0] - 1.0).abs() < 1e-14 && n0[1].abs() < 1e-14 && n0[2].abs() < 1e-14);
        assert!((n1[2] - 1.0).abs() < 1e-14 && n1[3].abs() < 1e-14 && n1[0].abs() < 1e-14);
        let mid = timoshenko_shape(phi, 0.1, 0.5);
        assert!(
            (mid[0] + mid[2] - 1.0).abs() < 1e-14,
            "translation partition of unity"
        );
    }
}
