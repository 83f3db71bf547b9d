//! Spectra of rail profiles: 1/3-octave roughness levels (dB re 1 µm, bands 250 mm ... 3.15 mm,
//! EN 15610 / ISO 3095 definition L = 10 lg(r_rms² / r0²), r0 = 1 µm) and the wear /
//! irregularity transfer function H(1/λ) = DFT(wear) / DFT(irregularity) on a 1/24-octave axis.
//!
//! Owns: band definitions, the FFT plan for one record length ([`SpectrumPlan`]), band levels,
//! cross-spectral transfer estimates, growth rates and dominant wavelengths. Records are
//! treated as periodic (the growth loop's profiles are periodic by construction; a measured
//! profile is made periodic by the roughness module). Must not do IO or hold run state.

use std::sync::Arc;

use rustfft::{Fft, FftPlanner, num_complex::Complex64};

/// Reference roughness r0 = 1 µm (EN 15610).
pub const R0_M: f64 = 1e-6;

/// Level reported for a band that holds no energy [dB] (a floor, not -inf, so that stored
/// spectra stay finite numbers).
pub const FLOOR_DB: f64 = -100.0;

/// 1/3-octave band centre wavelengths [m], 250 mm down to 3.15 mm (IEC 61260 preferred
/// values as used by ISO 3095 / EN 15610), longest first.
pub fn third_octave_centres_m() -> Vec<f64> {
    [
        250.0, 200.0, 160.0, 125.0, 100.0, 80.0, 63.0, 50.0, 40.0, 31.5, 25.0, 20.0, 16.0, 12.5,
        10.0, 8.0, 6.3, 5.0, 4.0, 3.15,
    ]
    .iter()
    .map(|mm| mm * 1e-3)
    .collect()
}

/// Exact (base-10) band edges of a nominal 1/3-octave centre: the exact centre is
/// 10^(n/10) in wavenumber, edges at ±1/20 decade (IEC 61260-1 base-ten system).
fn third_octave_edges_per_m(centre_m: f64) -> (f64, f64) {
    let n = (10.0 * (1.0 / centre_m).log10()).round();
    let exact = 10f64.powf(n / 10.0);
    (exact * 10f64.powf(-0.05), exact * 10f64.powf(0.05))
}

/// Wavelengths [m] of the 1/24-octave transfer-function axis, 250 mm ... ≈ 3.1 mm, longest
/// first (the contract's `OutputAxes::transfer_wavelengths_m`).
pub fn transfer_wavelengths_m() -> Vec<f64> {
    (0..=48 * 5 / 2)
        .map(|i| 0.25 * 2f64.powf(-(i as f64) / 24.0))
        .collect()
}

/// FFT plan for records of one length (plan once, use for every iteration).
#[derive(Clone)]
pub struct SpectrumPlan {
    n: usize,
    dx_m: f64,
    fwd: Arc<dyn Fft<f64>>,
    inv: Arc<dyn Fft<f64>>,
}

impl std::fmt::Debug for SpectrumPlan {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SpectrumPlan")
            .field("n", &self.n)
            .field("dx_m", &self.dx_m)
            .finish()
    }
}

impl SpectrumPlan {
    pub fn new(n: usize, dx_m: f64) -> Self {
        let mut planner = FftPlanner::new();
        Self {
            n,
            dx_m,
            fwd: planner.plan_fft_forward(n),
            inv: planner.plan_fft_inverse(n),
        }
    }
    pub fn len(&self) -> usize {
        self.n
    }
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }
    pub fn dx_m(&self) -> f64 {
        self.dx_m
    }
    /// Record length [m].
    pub fn length_m(&self) -> f64 {
        self.n as f64 * self.dx_m
    }
    /// Wavenumber 1/λ [1/m] of bin `j` (0..=n/2).
    pub fn wavenumber_per_m(&self, j: usize) -> f64 {
        j as f64 / self.length_m()
    }
    /// Forward DFT (no scaling).
    pub fn forward(&self, z: &[f64]) -> Vec<Complex64> {
        let mut buf: Vec<Complex64> = z.iter().map(|&x| Complex64::new(x, 0.0)).collect();
        self.fwd.process(&mut buf);
        buf
    }
    /// Inverse DFT with 1/n scaling, real part.
    pub fn inverse_real(&self, spec: &[Complex64]) -> Vec<f64> {
        let mut buf = spec.to_vec();
        self.inv.process(&mut buf);
        let s = 1.0 / self.n as f64;
        buf.iter().map(|c| c.re * s).collect()
    }
    /// Mean-square of the record in each wavenumber interval [lo, hi) [m²], from the
    /// one-sided power spectrum (Parseval: Σ_j |Z_j|²/n² over both sides = mean square).
    fn band_power(&self, spec: &[Complex64], lo: f64, hi: f64) -> (f64, usize) {
        let n = self.n;
        let mut p = 0.0;
        let mut count = 0;
        for (j, z) in spec.iter().enumerate().take(n / 2 + 1).skip(1) {
            let k = self.wavenumber_per_m(j);
            if k >= lo && k < hi {
                let two_sided = if 2 * j == n { 1.0 } else { 2.0 };
                p += two_sided * z.norm_sqr() / (n as f64 * n as f64);
                count += 1;
            }
        }
        (p, count)
    }
    /// 1/3-octave roughness levels [dB re 1 µm], order of [`third_octave_centres_m`].
    pub fn band_levels_db(&self, z: &[f64]) -> Vec<f64> {
        let spec = self.forward(z);
        self.band_levels_db_of_spectrum(&spec)
    }
    pub fn band_levels_db_of_spectrum(&self, spec: &[Complex64]) -> Vec<f64> {
        third_octave_centres_m()
            .iter()
            .map(|&c| {
                let (lo, hi) = third_octave_edges_per_m(c);
                let (p, _) = self.band_power(spec, lo, hi);
                level_db(p)
            })
            .collect()
    }
    /// H1 estimate of DFT(wear)/DFT(irregularity) in 1/24-octave bands around each of
    /// `wavelengths_m`: Σ W·conj(R) / Σ |R|². Returns (|H|, arg H) with arg in (-π, π];
    /// (0, 0) where the irregularity has no energy in the band.
    pub fn transfer(
        &self,
        wear: &[f64],
        irregularity: &[f64],
        wavelengths_m: &[f64],
    ) -> (Vec<f64>, Vec<f64>) {
        let w = self.forward(wear);
        let r = self.forward(irregularity);
        let half = 2f64.powf(1.0 / 48.0);
        let mut mag = Vec::with_capacity(wavelengths_m.len());
        let mut phase = Vec::with_capacity(wavelengths_m.len());
        let max_r = r.iter().skip(1).map(|c| c.norm_sqr()).fold(0.0, f64::max);
        for &l in wavelengths_m {
            let (lo, hi) = (1.0 / (l * half), half / l);
            let mut num = Complex64::new(0.0, 0.0);
            let mut den = 0.0;
            for j in 1..=self.n / 2 {
                let k = self.wavenumber_per_m(j);
                if k >= lo && k < hi {
                    num += w[j] * r[j].conj();
                    den += r[j].norm_sqr();
                }
            }
            if den > 1e-24 * max_r && den > 0.0 {
                let h = num / den;
                mag.push(h.norm());
                phase.push(h.arg());
            } else {
                mag.push(0.0);
                phase.push(0.0);
            }
        }
        (mag, phase)
    }
}

/// Level of a mean-square value [dB re 1 µm], floored at [`FLOOR_DB`].
pub fn level_db(mean_square_m2: f64) -> f64 {
    if mean_square_m2 > 0.0 {
        (10.0 * (mean_square_m2 / (R0_M * R0_M)).log10()).max(FLOOR_DB)
    } else {
        FLOOR_DB
    }
}

/// Growth rate per band [dB per 100 000 passages] between two level spectra.
pub fn growth_rate_db_per_1e5(before: &[f64], after: &[f64], passages: f64) -> Vec<f64> {
    before
        .iter()
        .zip(after)
        .map(|(b, a)| {
            if passages > 0.0 {
                (a - b) / passages * 1e5
            } else {
                0.0
            }
        })
        .collect()
}

/// Dominant wavelengths: band centres where the growth rate is positive and a local maximum
/// over its neighbours, strongest first, at most `max`.
pub fn dominant_wavelengths(centres_m: &[f64], rate: &[f64], max: usize) -> Vec<f64> {
    let n = rate.len();
    let mut peaks: Vec<(f64, f64)> = (0..n)
        .filter(|&i| {
            rate[i] > 0.0
                && (i == 0 || rate[i] >= rate[i - 1])
                && (i + 1 == n || rate[i] >= rate[i + 1])
        })
        .map(|i| (rate[i], centres_m[i]))
        .collect();
    peaks.sort_by(|a, b| b.0.total_cmp(&a.0));
    peaks.into_iter().take(max).map(|(_, l)| l).collect()
}

/// A multi-sine record of `n` samples with components of `amplitude_m` on the DFT bins `bins`
/// and deterministic phases 0.7 j²: an irregularity whose per-bin response is read exactly.
pub fn multisine(n: usize, bins: &[usize], amplitude_m: f64) -> Vec<f64> {
    (0..n)
        .map(|i| {
            bins.iter()
                .map(|&j| {
                    let ph = 0.7 * j as f64 * j as f64;
                    amplitude_m
                        * (std::f64::consts::TAU * j as f64 * i as f64 / n as f64 + ph).cos()
                })
                .sum()
        })
        .collect()
}

/// DFT bin `j` of a real record (no normalisation).
pub fn dft_bin(z: &[f64], j: usize) -> Complex64 {
    let n = z.len() as f64;
    z.iter()
        .enumerate()
        .map(|(i, x)| Complex64::from_polar(*x, -std::f64::consts::TAU * j as f64 * i as f64 / n))
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sinusoid(n: usize, dx: f64, amp: f64, lambda: f64, phase: f64) -> Vec<f64> {
        (0..n)
            .map(|i| amp * (2.0 * std::f64::consts::PI * i as f64 * dx / lambda + phase).sin())
            .collect()
    }

    /// Reference: published-tables.md §2.5 "A sinusoid of amplitude A gives a band level of
    /// 10·lg(A²/2); for A = 3 µm at λ = 1 cm that is 6.53 dB". Tolerance 1e-9 dB (exact
    /// periodic record, Parseval).
    #[test]
    fn sinusoid_band_level_matches_analytic() {
        let dx = 2.5e-4;
        let n = 4000; // 1 m: 100 wavelengths of 1 cm
        let plan = SpectrumPlan::new(n, dx);
        let z = sinusoid(n, dx, 3e-6, 0.01, 0.3);
        let l = plan.band_levels_db(&z);
        let centres = third_octave_centres_m();
        let i = centres
            .iter()
            .position(|&c| (c - 0.01).abs() < 1e-9)
            .expect("10 mm band");
        let want = 10.0 * (4.5f64).log10();
        assert!(
            (l[i] - want).abs() < 1e-9,
            "10 mm band {} vs {want} dB (±1e-9)",
            l[i]
        );
        assert!((want - 6.53).abs() < 0.005);
        for (j, lj) in l.iter().enumerate() {
            if j != i {
                assert!(*lj < -90.0, "band {j} must be empty, got {lj} dB");
            }
        }
    }

    /// Analytic: wear = c·r shifted by a quarter wavelength has |H| = c, arg H = -π/2 (a
    /// delay of λ/4 is e^{-iπ/2} for our forward DFT convention). Tolerance 1e-9.
    #[test]
    fn transfer_of_scaled_shifted_sinusoid() {
        let dx = 5e-4;
        let n = 2000;
        let lambda = 0.05;
        let plan = SpectrumPlan::new(n, dx);
        let r = sinusoid(n, dx, 1e-6, lambda, 0.0);
        let w = sinusoid(n, dx, 0.25e-6, lambda, -std::f64::consts::FRAC_PI_2);
        let (mag, ph) = plan.transfer(&w, &r, &[lambda]);
        assert!((mag[0] - 0.25).abs() < 1e-9, "|H| {} vs 0.25", mag[0]);
        assert!(
            (ph[0] + std::f64::consts::FRAC_PI_2).abs() < 1e-9,
            "arg H {} vs -π/2",
            ph[0]
        );
        // Opposite sign (wear in troughs): phase π.
        let w2: Vec<f64> = r.iter().map(|x| -0.1 * x).collect();
        let (m2, p2) = plan.transfer(&w2, &r, &[lambda]);
        assert!((m2[0] - 0.1).abs() < 1e-9 && (p2[0].abs() - std::f64::consts::PI).abs() < 1e-9);
    }

    #[test]
    fn band_edges_tile_without_gaps() {
        let c = third_octave_centres_m();
        for w in c.windows(2) {
            let (_, hi_long) = third_octave_edges_per_m(w[0]);
            let (lo_short, _) = third_octave_edges_per_m(w[1]);
            assert!((hi_long - lo_short).abs() < 1e-9 * hi_long, "{w:?}");
        }
    }

    #[test]
    fn dominant_wavelengths_are_positive_local_maxima() {
        let c = [0.1, 0.08, 0.063, 0.05, 0.04];
        let r = [0.0, 2.0, 1.0, 3.0, -1.0];
        assert_eq!(dominant_wavelengths(&c, &r, 3), vec![0.05, 0.08]);
    }
}
