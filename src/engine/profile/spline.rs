//! Natural cubic spline through sampled profile points (profiles read from files).
//!
//! Owns interpolation of a function y(t) with first and second derivatives; must not know
//! whether it describes a wheel or a rail.

use super::ProfileError;

/// Natural cubic spline: value, slope and curvature continuous; zero second derivative at ends.
#[derive(Debug, Clone, PartialEq)]
pub struct CubicSpline {
    t: Vec<f64>,
    y: Vec<f64>,
    /// Second derivatives at the knots.
    m: Vec<f64>,
}

impl CubicSpline {
    /// Fit through points with strictly increasing `t`.
    pub fn new(t: Vec<f64>, y: Vec<f64>) -> Result<Self, ProfileError> {
        let n = t.len();
        if n < 4 || y.len() != n {
            return Err(ProfileError::TooFewPoints {
                found: n,
                needed: 4,
            });
        }
        for (i, w) in t.windows(2).enumerate() {
            if !(w[1] > w[0]) {
                return Err(ProfileError::NotMonotonic { index: i + 1 });
            }
        }
        if t.iter().chain(y.iter()).any(|v| !v.is_finite()) {
            return Err(ProfileError::NotFinite);
        }
        // Tridiagonal system for the knot second derivatives (Thomas algorithm).
        let mut m = vec![0.0; n];
        let mut c_prime = vec![0.0; n];
        let mut d_prime = vec![0.0; n];
        for i in 1..n - 1 {
            let h0 = t[i] - t[i - 1];
            let h1 = t[i + 1] - t[i];
            let a = h0 / 6.0;
            let b = (h0 + h1) / 3.0;
            let c = h1 / 6.0;
            let d = (y[i + 1] - y[i]) / h1 - (y[i] - y[i - 1]) / h0;
            let denom = b - a * c_prime[i - 1];
            c_prime[i] = c / denom;
            d_prime[i] = (d - a * d_prime[i - 1]) / denom;
        }
        for i in (1..n - 1).rev() {
            m[i] = d_prime[i] - c_prime[i] * m[i + 1];
        }
        Ok(Self { t, y, m })
    }

    /// Domain [t_first, t_last].
    pub fn domain(&self) -> (f64, f64) {
        (self.t[0], self.t[self.t.len() - 1])
    }

    /// Value, first and second derivative at `x` (clamped into the domain).
    pub fn eval(&self, x: f64) -> (f64, f64, f64) {
        let n = self.t.len();
        let x = x.clamp(self.t[0], self.t[n - 1]);
        let i = match self.t.partition_point(|&v| v <= x) {
            0 => 0,
            k if k >= n => n - 2,
            k => k - 1,
        };
        let h = self.t[i + 1] - self.t[i];
        let a = (self.t[i + 1] - x) / h;
        let b = (x - self.t[i]) / h;
        let (m0, m1) = (self.m[i], self.m[i + 1]);
        let v = a * self.y[i]
            + b * self.y[i + 1]
            + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * h * h / 6.0;
        let d = (self.y[i + 1] - self.y[i]) / h - (3.0 * a * a - 1.0) / 6.0 * h * m0
            + (3.0 * b * b - 1.0) / 6.0 * h * m1;
        let dd = a * m0 + b * m1;
        (v, d, dd)
    }
}
