//! Initial rail roughness profiles: a broadband profile with a given 1/3-octave spectrum and
//! seeded random phases (default the ISO 3095:2013 limit), a single wavelength, or a measured
//! profile. All profiles are periodic over the simulated segment, zero-mean, sampled at dx.
//!
//! Owns the standard spectra (with sources) and the synthesis. Must not do IO; randomness only
//! from `ChaCha8Rng` seeded by the caller.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rustfft::num_complex::Complex64;

use super::scenario::RoughnessSpec;
use super::spectrum::{R0_M, SpectrumPlan, third_octave_centres_m};

/// ISO 3095:2013 rail-roughness limit, dB re 1 µm, at the 1/3-octave band centres
/// 250 mm ... 3.15 mm. Source: published-tables.md §2.5 (ISO 3095:2013 Figure 2, EN 15610
/// Annex B.9.2 prints the same values).
pub const ISO3095_LIMIT_DB: [f64; 20] = [
    13.0, 11.0, 9.0, 7.0, 4.9, 2.9, 0.9, -1.1, -3.2, -5.0, -5.6, -6.2, -6.8, -7.4, -8.0, -8.6,
    -9.2, -9.8, -10.4, -11.0,
];

/// CNOSSOS-EU "Average network" rail roughness, dB re 1 µm, same bands. Source: presets.md
/// §6.2 (NoiseModelling RailwayCnossosEU_2020.json, bands from 2000 mm; we take 250 mm on).
pub const CNOSSOS_AVERAGE_DB: [f64; 20] = [
    9.0, 6.5, 5.5, 5.0, 3.5, 2.0, 0.1, -0.2, -0.3, -0.8, -3.0, -5.0, -7.0, -8.0, -9.0, -10.0,
    -12.0, -13.0, -14.0, -15.0,
];

/// Why a roughness profile could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RoughnessError {
    #[error("unknown spectrum `{0}`")]
    UnknownSpectrum(String),
    #[error("band {band_m} m holds no wavenumber bin of a {length_m} m record (make it longer)")]
    BandNotResolved { band_m: f64, length_m: f64 },
}

/// Levels [dB] of a named standard spectrum.
pub fn standard_spectrum_db(name: &str) -> Option<[f64; 20]> {
    match name {
        "iso3095-limit" => Some(ISO3095_LIMIT_DB),
        "cnossos-average" => Some(CNOSSOS_AVERAGE_DB),
        _ => None,
    }
}

/// A periodic profile whose 1/3-octave levels equal `levels_db` exactly: the band's mean
/// square is spread evenly over the DFT bins inside the band, each with a random phase drawn
/// from `ChaCha8Rng::seed_from_u64(seed)`. Wavenumbers outside 250 mm ... 3.15 mm get none.
pub fn from_band_levels(
    plan: &SpectrumPlan,
    levels_db: &[f64],
    seed: u64,
) -> Result<Vec<f64>, RoughnessError> {
    let n = plan.len();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut spec = vec![Complex64::new(0.0, 0.0); n];
    for (&c, &l) in third_octave_centres_m().iter().zip(levels_db) {
        let nb = (10.0 * (1.0 / c).log10()).round();
        let exact = 10f64.powf(nb / 10.0);
        let (lo, hi) = (exact * 10f64.powf(-0.05), exact * 10f64.powf(0.05));
        let bins: Vec<usize> = (1..n.div_ceil(2))
            .filter(|&j| {
                let k = plan.wavenumber_per_m(j);
                k >= lo && k < hi
            })
            .collect();
        if bins.is_empty() {
            return Err(RoughnessError::BandNotResolved {
                band_m: c,
                length_m: plan.length_m(),
            });
        }
        let ms = R0_M * R0_M * 10f64.powf(l / 10.0);
        // Mean square of one bin pair j, n-j with |Z_j| = A: 2A²/n². Spread evenly.
        let amp = (ms / bins.len() as f64 / 2.0).sqrt() * n as f64;
        for j in bins {
            let phi: f64 = rng.random::<f64>() * std::f64::consts::TAU;
            let z = Complex64::from_polar(amp, phi);
            spec[j] = z;
            spec[n - j] = z.conj();
        }
    }
    Ok(plan.inverse_real(&spec))
}

/// Build the initial irregularity of one rail. `rail_index` decorrelates the rails' phases.
pub fn initial_profile(
    spec: &RoughnessSpec,
    plan: &SpectrumPlan,
    seed: u64,
    rail_index: u64,
) -> Result<Vec<f64>, RoughnessError> {
    let n = plan.len();
    let dx = plan.dx_m();
    match spec {
        RoughnessSpec::Spectrum {
            spectrum,
            offset_db,
            levels_db,
        } => {
            let base: Vec<f64> = match (spectrum.as_str(), levels_db) {
                ("custom", Some(l)) => l.clone(),
                (name, _) => standard_spectrum_db(name)
                    .ok_or_else(|| RoughnessError::UnknownSpectrum(name.into()))?
                    .to_vec(),
            };
            let levels: Vec<f64> = base.iter().map(|l| l + offset_db).collect();
            // Distinct, reproducible stream per rail (splitmix-like odd constant).
            let s = seed ^ rail_index.wrapping_mul(0x9E37_79B9_7F4A_7C15);
            from_band_levels(plan, &levels, s)
        }
        RoughnessSpec::SingleWavelength {
            wavelength_m,
            amplitude_m,
        } => {
            // Snap to a whole number of wavelengths over the periodic segment.
            let cycles = (plan.length_m() / wavelength_m).round().max(1.0);
            let k = std::f64::consts::TAU * cycles / plan.length_m();
            Ok((0..n)
                .map(|i| amplitude_m * (k * i as f64 * dx).sin())
                .collect())
        }
        RoughnessSpec::Measured { dx_m, z_m } => {
            // Linear resampling, repeated periodically, mean removed.
            let len_in = z_m.len() as f64 * dx_m;
            let mut out: Vec<f64> = (0..n)
                .map(|i| {
                    let x = (i as f64 * dx).rem_euclid(len_in) / dx_m;
                    let i0 = x.floor() as usize % z_m.len();
                    let i1 = (i0 + 1) % z_m.len();
                    let t = x - x.floor();
                    z_m[i0] * (1.0 - t) + z_m[i1] * t
                })
                .collect();
            let mean = out.iter().sum::<f64>() / n as f64;
            out.iter_mut().for_each(|z| *z -= mean);
            Ok(out)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The synthesised profile reproduces the ISO 3095 limit levels it was built from
    /// (published-tables.md §2.5) to 1e-9 dB in every band: the construction is exact by
    /// Parseval on a periodic record.
    #[test]
    fn iso_profile_has_iso_levels() {
        let plan = SpectrumPlan::new(4000, 5e-4);
        let z = from_band_levels(&plan, &ISO3095_LIMIT_DB, 7).expect("profile");
        let l = plan.band_levels_db(&z);
        for (i, (a, b)) in l.iter().zip(ISO3095_LIMIT_DB.iter()).enumerate() {
            assert!((a - b).abs() < 1e-9, "band {i}: {a} vs {b} dB (±1e-9)");
        }
        // 8 cm band +2.9 dB -> r_rms ≈ 1.40 µm (published-tables.md §2.5).
        let mean = z.iter().sum::<f64>() / z.len() as f64;
        assert!(mean.abs() < 1e-15);
    }

    #[test]
    fn same_seed_same_profile_other_seed_other_profile() {
        let plan = SpectrumPlan::new(2048, 5e-4);
        let a = from_band_levels(&plan, &ISO3095_LIMIT_DB, 3).expect("a");
        let b = from_band_levels(&plan, &ISO3095_LIMIT_DB, 3).expect("b");
        let c = from_band_levels(&plan, &ISO3095_LIMIT_DB, 4).expect("c");
        assert_eq!(a, b, "bit-identical for the same seed");
        assert_ne!(a, c);
    }

    #[test]
    fn too_short_record_is_an_error_not_a_silent_gap() {
        let plan = SpectrumPlan::new(500, 5e-4); // 0.25 m cannot resolve the 250 mm band
        assert!(matches!(
            from_band_levels(&plan, &ISO3095_LIMIT_DB, 1),
            Err(RoughnessError::BandNotResolved { .. })
        ));
    }

    /// Single wavelength: amplitude A gives 10 lg(A²/2 / r0²) in its band
    /// (published-tables.md §2.5), ±1e-9 dB.
    #[test]
    fn single_wavelength_level() {
        let plan = SpectrumPlan::new(2000, 5e-4);
        let spec = RoughnessSpec::SingleWavelength {
            wavelength_m: 0.05,
            amplitude_m: 2e-6,
        };
        let z = initial_profile(&spec, &plan, 0, 0).expect("sine");
        let l = plan.band_levels_db(&z);
        let i = third_octave_centres_m()
            .iter()
            .position(|&c| (c - 0.05).abs() < 1e-12)
            .expect("band");
        assert!((l[i] - 10.0 * 2.0f64.log10()).abs() < 1e-9, "{}", l[i]);
    }

    #[test]
    fn measured_profile_is_resampled_and_zero_mean() {
        let plan = SpectrumPlan::new(100, 1e-3);
        let z_m: Vec<f64> = (0..50).map(|i| 1e-6 + 1e-7 * i as f64).collect();
        let spec = RoughnessSpec::Measured { dx_m: 2e-3, z_m };
        let z = initial_profile(&spec, &plan, 0, 0).expect("measured");
        assert_eq!(z.len(), 100);
        assert!(z.iter().sum::<f64>().abs() < 1e-15);
        // Halfway between samples 0 and 1 the value is their mean.
        assert!(((z[1] - z[0]) - 0.5e-7).abs() < 1e-15);
    }
}
