//! Spectra: 1/3-octave roughness levels and 1/24-octave transfer functions.
//! (Owned by the growth-loop issue; starts with the band definition.)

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
