//! Where a time-domain passage runs on the finite track: the run-in before the measured pass,
//! the margins to the clamped track ends, and the track length that needs.

/// Margin between the run and each clamped end of the finite track: 5 sleeper bays at least
/// (the clamped ends reflect bending waves; 5 bays of 0.65 m give > 20 dB of decay at the
/// track decay rates of published-tables.md §2.7 above 100 Hz [U]).
pub fn track_margin_m(sleeper_spacing_m: f64) -> f64 {
    5.0 * sleeper_spacing_m
}

/// Run-in length [m] before the measured pass: 0.1 s of travel (ten periods of the 100 Hz
/// wheelset modes, whose decay through the creep damping is faster than that), at least
/// 0.3 m.
pub fn run_in_m(speed_m_s: f64) -> f64 {
    (0.1 * speed_m_s).max(0.3)
}

/// The track length a time-domain passage needs for `segment_m` [m]: run-in, the segment,
/// twice the wheelbase (the trailing wheelset's run-in and its measured pass) and the margins.
pub fn required_track_length_m(
    speed_m_s: f64,
    segment_m: f64,
    wheelbase_m: f64,
    sleeper_spacing_m: f64,
) -> f64 {
    run_in_m(speed_m_s) + segment_m + 2.0 * wheelbase_m + 2.0 * track_margin_m(sleeper_spacing_m)
}
