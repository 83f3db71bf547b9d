//! The generalized symmetric-definite eigenproblem K φ = ω² M φ (dense, faer).
//!
//! Method: Cholesky M = L Lᵀ, standard problem A = L⁻¹ K L⁻ᵀ solved by faer's self-adjoint
//! eigen decomposition, shapes φ = L⁻ᵀ y, which are then mass-normalised (φᵀ M φ = 1)
//! (Golub & Van Loan, Matrix Computations 4th ed., §8.7.2). Owns only this solve.

use faer::{Mat, Side};

use super::FemError;

/// Mass-normalised real modes, sorted by frequency.
#[derive(Debug, Clone)]
pub struct RealModes {
    /// Angular eigenfrequencies ω in rad/s (ascending).
    pub omega_rad_s: Vec<f64>,
    /// Shapes, one column per mode (n_dof × n_modes), with φᵀ M φ = I.
    pub shapes: Mat<f64>,
}

impl RealModes {
    /// Frequencies in Hz.
    pub fn freq_hz(&self) -> Vec<f64> {
        self.omega_rad_s
            .iter()
            .map(|w| w / (2.0 * std::f64::consts::PI))
            .collect()
    }

    /// Keeps the modes with f ≤ `cutoff_hz`.
    pub fn truncate_hz(&self, cutoff_hz: f64) -> RealModes {
        let w_cut = 2.0 * std::f64::consts::PI * cutoff_hz;
        let n = self.omega_rad_s.iter().take_while(|w| **w <= w_cut).count();
        RealModes {
            omega_rad_s: self.omega_rad_s[..n].to_vec(),
            shapes: self.shapes.subcols(0, n).to_owned(),
        }
    }
}

/// Solves K φ = ω² M φ for all modes. `k` and `m` symmetric, `m` positive definite.
/// Tiny negative ω² (round-off of rigid modes, |ω²| below 1e-9 of the largest) are clamped
/// to zero; larger negative values are an error.
pub fn generalized_modes(k: &Mat<f64>, m: &Mat<f64>) -> Result<RealModes, FemError> {
    let n = k.nrows();
    let llt = m
        .llt(Side::Lower)
        .map_err(|e| FemError::MassNotPositiveDefinite {
            detail: format!("{e:?}"),
        })?;
    let l = llt.L();
    // X = L⁻¹ K, then A = L⁻¹ Xᵀ = L⁻¹ K L⁻ᵀ.
    let mut x = k.clone();
    l.solve_lower_triangular_in_place(x.as_mut());
    let mut a = x.transpose().to_owned();
    l.solve_lower_triangular_in_place(a.as_mut());
    // Symmetrise against round-off before the self-adjoint solve.
    let a = Mat::from_fn(n, n, |i, j| 0.5 * (a[(i, j)] + a[(j, i)]));
    let evd = a
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| FemError::EigenNoConvergence {
            what: "self-adjoint",
            size: n,
        })?;
    let s = evd.S();
    let mut shapes = evd.U().to_owned();
    l.transpose()
        .solve_upper_triangular_in_place(shapes.as_mut());
    let s_max = (0..n).map(|i| s[i].abs()).fold(0.0, f64::max);
    let mut omega = Vec::with_capacity(n);
    for i in 0..n {
        let w2 = s[i];
        if !w2.is_finite() || w2 < -1e-9 * s_max.max(1.0) {
            return Err(FemError::NegativeEigenvalue {
                index: i,
                omega_sq: w2,
            });
        }
        omega.push(w2.max(0.0).sqrt());
    }
    // Mass normalisation (already ≈ 1 from the Cholesky transform; renormalise exactly).
    let mphi = m * &shapes;
    for j in 0..n {
        let mut mm = 0.0;
        for r in 0..n {
            mm += shapes[(r, j)] * mphi[(r, j)];
        }
        let scale = 1.0 / mm.sqrt();
        for r in 0..n {
            shapes[(r, j)] *= scale;
        }
    }
    Ok(RealModes {
        omega_rad_s: omega,
        shapes,
    })
}
