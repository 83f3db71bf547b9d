//! Direct frequency response of the full FE model: the dynamic stiffness
//! Z(ω) = K − ω² M + iω C is banded when DOFs are numbered along the structure, and is
//! factorised per frequency by banded Gaussian elimination without pivoting
//! (Golub & Van Loan, 4th ed., §4.3.5). A pivot below 1e-13 of the largest diagonal is
//! reported as [`FemError::SingularDynamicStiffness`] instead of dividing by it.
//!
//! Owns: band storage and the complex banded solve. Must not: choose frequencies or DOFs.

use faer::{Mat, c64};

use super::FemError;

/// K, M and C stored as bands of half-width `bw` (entries with |i − j| ≤ bw).
#[derive(Debug, Clone)]
pub struct BandedSystem {
    n: usize,
    bw: usize,
    // row-major band: index (i, j) -> i * (2 bw + 1) + (j + bw − i)
    k: Vec<f64>,
    m: Vec<f64>,
    c: Vec<f64>,
    /// Imaginary (hysteretic, loss-factor) stiffness H, N/m: Z = K − ω²M + i(ωC + H).
    h: Vec<f64>,
}

impl BandedSystem {
    /// Extracts the band of dense symmetric K, M, C (half-width found from the nonzeros).
    pub fn from_dense(k: &Mat<f64>, m: &Mat<f64>, c: &Mat<f64>) -> BandedSystem {
        Self::from_dense_hysteretic(k, m, c, None)
    }

    /// As [`Self::from_dense`], plus a frequency-independent imaginary stiffness `h`
    /// (hysteretic damping, η k per layer): frequency domain only, it has no causal
    /// time-domain counterpart.
    pub fn from_dense_hysteretic(
        k: &Mat<f64>,
        m: &Mat<f64>,
        c: &Mat<f64>,
        h: Option<&Mat<f64>>,
    ) -> BandedSystem {
        let n = k.nrows();
        let hv = |i: usize, j: usize| h.map_or(0.0, |h| h[(i, j)]);
        let mut bw = 0;
        for i in 0..n {
            for j in i..n {
                if k[(i, j)] != 0.0 || m[(i, j)] != 0.0 || c[(i, j)] != 0.0 || hv(i, j) != 0.0 {
                    bw = bw.max(j - i);
                }
            }
        }
        let w = 2 * bw + 1;
        let mut kb = vec![0.0; n * w];
        let mut mb = vec![0.0; n * w];
        let mut cb = vec![0.0; n * w];
        let mut hb = vec![0.0; n * w];
        for i in 0..n {
            let lo = i.saturating_sub(bw);
            let hi = (i + bw).min(n - 1);
            for j in lo..=hi {
                let idx = i * w + (j + bw - i);
                kb[idx] = k[(i, j)];
                mb[idx] = m[(i, j)];
                cb[idx] = c[(i, j)];
                hb[idx] = hv(i, j);
            }
        }
        BandedSystem {
            n,
            bw,
            k: kb,
            m: mb,
            c: cb,
            h: hb,
        }
    }

    /// Number of DOFs.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Half bandwidth.
    pub fn half_bandwidth(&self) -> usize {
        self.bw
    }

    /// Solves Z(ω) x = f for complex right-hand sides `rhs` (each length n), in place.
    pub fn solve(&self, freq_hz: f64, rhs: &mut [Vec<c64>]) -> Result<(), FemError> {
        let n = self.n;
        let bw = self.bw;
        let w = 2 * bw + 1;
        let om = 2.0 * std::f64::consts::PI * freq_hz;
        let mut z: Vec<c64> = (0..n * w)
            .map(|i| c64::new(self.k[i] - om * om * self.m[i], om * self.c[i] + self.h[i]))
            .collect();
        let mut diag_max: f64 = 0.0;
        for i in 0..n {
            diag_max = diag_max.max(z[i * w + bw].norm());
        }
        for p in 0..n {
            let piv = z[p * w + bw];
            if piv.norm() <= 1e-13 * diag_max || !piv.norm().is_finite() {
                return Err(FemError::SingularDynamicStiffness {
                    freq_hz,
                    row: p,
                    pivot: piv.norm(),
                });
            }
            let hi = (p + bw).min(n - 1);
            for i in p + 1..=hi {
                let f = z[i * w + (p + bw - i)] / piv;
                if f == c64::new(0.0, 0.0) {
                    continue;
                }
                for j in p..=hi {
                    let upd = f * z[p * w + (j + bw - p)];
                    z[i * w + (j + bw - i)] -= upd;
                }
                for r in rhs.iter_mut() {
                    let upd = f * r[p];
                    r[i] -= upd;
                }
            }
        }
        for r in rhs.iter_mut() {
            for p in (0..n).rev() {
                let hi = (p + bw).min(n - 1);
                let mut s = r[p];
                for j in p + 1..=hi {
                    s -= z[p * w + (j + bw - p)] * r[j];
                }
                r[p] = s / z[p * w + bw];
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The banded solve equals faer's dense LU on a banded complex system (1e-12 relative).
    #[test]
    fn banded_matches_dense_lu() {
        let n = 40;
        let mut k = Mat::<f64>::zeros(n, n);
        let mut m = Mat::<f64>::zeros(n, n);
        let mut c = Mat::<f64>::zeros(n, n);
        for i in 0..n {
            k[(i, i)] = 5.0 + (i % 7) as f64;
            m[(i, i)] = 1.0 + 0.1 * (i % 3) as f64;
            c[(i, i)] = 0.05;
            for j in i + 1..(i + 4).min(n) {
                let v = -0.5 / (j - i) as f64;
                k[(i, j)] = v;
                k[(j, i)] = v;
                m[(i, j)] = 0.01 * v;
                m[(j, i)] = 0.01 * v;
            }
        }
        let band = BandedSystem::from_dense(&k, &m, &c);
        assert_eq!(band.half_bandwidth(), 3);
        let f = 0.31;
        let om = 2.0 * std::f64::consts::PI * f;
        let z = Mat::<c64>::from_fn(n, n, |i, j| {
            c64::new(k[(i, j)] - om * om * m[(i, j)], om * c[(i, j)])
        });
        let rhs = Mat::<c64>::from_fn(n, 1, |i, _| c64::new(1.0 + i as f64, -0.5));
        let x = faer::linalg::solvers::Solve::solve(&z.partial_piv_lu(), &rhs);
        let mut r = vec![(0..n).map(|i| rhs[(i, 0)]).collect::<Vec<_>>()];
        band.solve(f, &mut r).expect("band solve");
        for i in 0..n {
            let e = (r[0][i] - x[(i, 0)]).norm() / x[(i, 0)].norm();
            assert!(
                e < 1e-12,
                "row {i}: {} vs {} (tol 1e-12)",
                r[0][i],
                x[(i, 0)]
            );
        }
    }
}
