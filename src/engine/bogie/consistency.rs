//! Joint consistency search of the C20-like bogie against the thesis's curving trends
//! (issue 3; thesis-facts.md, "Curving of the C20 bogie").
//!
//! Owns: the unverified ([U]) bogie and track-interface parameters with their documented
//! ranges ([`PARAMETERS`]), a seeded Latin hypercube over them ([`latin_hypercube`]), and
//! the pass/fail evaluation of every thesis curving trend with a signed margin
//! ([`evaluate`]). Must not print, time or parallelise (the CLI `corrugation curving
//! --consistency` does), nor solve the equilibrium itself ([`super::curving`] does).
//!
//! # Parameters and ranges (values the thesis does not give; [V] values stay fixed)
//! See [`PARAMETERS`] for each range and its source. Fixed: wheel radius 0.40 m (presets.md
//! §7 [V]), S1002 / BV50 1:40 (thesis), cant 91 mm (equilibrium 31 km/h at R = 125 m,
//! thesis [C]), friction 0.6 dry / 0.1 gauge face (thesis), axlebox semi-spacing 1.0 m and
//! air-spring semi-spacing 1.0 m (their effect is the yaw stiffnesses 2 kx b_p² and
//! 2 k_sx b_s², covered by the kx and k_sx ranges).
//!
//! # Criteria (written from the thesis wording before any search result was seen)
//! Cases: R = 125 m at 32.5 km/h ("32.5 km/h studied"), µ 0.6 unless said; the sliding
//! radii use the thesis sweep pairing (R 100 m at 30 km/h, + 2.5 km/h per 25 m). A contact
//! is *loaded* when N > 1 kN and *fully sliding* when Kalker's linear force reaches 3µN
//! ([`super::curving::ContactResult::full_slip_ratio`] ≥ 1). The *main* contact of a wheel
//! is its loaded contact with the largest N. Each margin is signed, > 0 when passing.
//! 1. [`Trend::LeadingAttacksTrailingRadial`] — "large angle of attack of the leading
//!    wheelset; trailing wheelset near radial but with large longitudinal creep forces":
//!    leading AoA ≥ 5 mrad, |trailing AoA| ≤ 0.15 × leading, the trailing wheelset's largest
//!    |Fξ|/N ≥ 0.3 (half of µ). Margin: the smallest of (AoA − 5)/5, 1 − |trail|/(0.15 lead),
//!    (|Fξ|/N)/0.3 − 1.
//! 2. [`Trend::LeadingSlidesBothRailsR125`] — "at the leading wheelset full sliding on both
//!    rails at all studied speeds for R = 125 m": the leading main contacts on both rails
//!    slide at 32.5 km/h (one speed evaluated). Margin: smaller full-slip ratio − 1.
//! 3. [`Trend::LowRailSlidingLimit`] — "full sliding at the low-rail contact of the leading
//!    wheelset for radii below about 150 m" (issue 3: "and not above"): the leading low-rail
//!    main contact slides at R = 100 and 125 m and does not at 175 and 200 m (150 m, "about",
//!    either way). Margin: the smallest of ratio(100) − 1, ratio(125) − 1, 1 − ratio(175),
//!    1 − ratio(200). Metric: the largest of the radii 100, 125, 150, 175, 200 m that slides.
//! 4. [`Trend::FrictionModifierSlidesAll`] — "friction 0.3: full sliding in all contacts":
//!    every loaded contact of both wheelsets slides at µ 0.3. Margin: smallest ratio − 1.
//! 5. [`Trend::FrictionModifierLargerAoA`] — "larger angle of attack of the leading
//!    wheelset" at µ 0.3: AoA(µ 0.3) − AoA(µ 0.6) ≥ 0.1 mrad (0.6 % of ≈ 16 mrad; more than
//!    the solver's resolution, ≈ 0.01 mrad at the 5 N residual). Margin: difference − 0.1
//!    (mrad).
//! 6. [`Trend::SoftAoaRatio`] — primary longitudinal stiffness × 0.01: "angle of attack about
//!    three times smaller": stiff/soft leading AoA within a factor 1.5 of 3, i.e. 2–4.5.
//!    Margin: ln 1.5 − |ln(ratio/3)| (−∞ if the soft AoA is ≤ 0).
//! 7. [`Trend::SoftCutHigh`] — "lateral creep forces on the leading wheelset 69 % (high
//!    rail) ... smaller": the leading high-rail ΣFη (all its contacts) cut by 69 ± 15
//!    percentage points ("roughly"). Margin: 15 − |cut − 69| (pp).
//! 8. [`Trend::SoftCutLow`] — "... and 35 % (low rail) smaller": 35 ± 15 pp. Margin:
//!    15 − |cut − 35| (pp).
//! 9. [`Trend::SoftNoSlidingR100`] — "no full sliding even at R = 100 m": no loaded contact
//!    of the soft bogie slides at R = 100 m, 30 km/h. Margin: 1 − largest ratio.
//! 10. [`Trend::TractionIncreasesAoA`] — "a driving moment of 10.5 kNm on both wheelsets
//!     worsens curving (larger angle of attack)": AoA(10.5 kN·m) − AoA(0) ≥ 0.1 mrad.
//!     Margin: difference − 0.1 (mrad).
//!
//! A set whose solves do not all converge fails the trends that need the missing solve
//! (reported as not converged, never as a pass).
//!
//! # Result (`corrugation curving --consistency --sets 300 --seed 1`, release, 2591 s wall on
//! 2 shared cores)
//! 281 of 300 sets converge in all 9 solves (8 miss a sliding-radius solve, 11 the soft
//! bogie at R = 100 m). **No set passes all 10 trends**; the most any set passes is 6 (3
//! sets); by number passed 0…10: [0, 4, 117, 76, 79, 21, 3, 0, 0, 0, 0]. Passes per trend:
//!
//! | trend                 | pass | not conv. | median metric |
//! |-----------------------|------|-----------|---------------|
//! | 1 lead AoA, trail rad.| 276  | 0         | 17.6 mrad     |
//! | 2 lead slides, R 125  | 300  | 0         | ratio 1.53    |
//! | 3 low-rail limit ≈150 | 47   | 8         | 175 m         |
//! | 4 µ 0.3 all slide     | 66   | 0         | ratio 0.76    |
//! | 5 µ 0.3 larger AoA    | 62   | 0         | −0.51 mrad    |
//! | 6 soft AoA ratio ≈ 3  | 1    | 0         | 1.4e4         |
//! | 7 soft cut high 69 %  | 2    | 0         | 7 %           |
//! | 8 soft cut low 35 %   | 16   | 0         | 92 %          |
//! | 9 soft no slide R 100 | 7    | 11        | ratio 49      |
//! | 10 traction larger AoA| 128  | 0         | +0.03 mrad    |
//!
//! Mutually exclusive in this model class (co-pass counts, both trends reachable alone):
//! 4 and 5 — 66 and 62 sets, **0 together** (the best joint set, 198: +0.25 mrad but a
//! contact at 0.89 of full slip). The gauge decides both (Spearman ρ of the margin −0.64 and
//! +0.51): "all slide" passes in 33/75 sets of the lowest gauge quarter (1435–1437.5 mm) and
//! 0/75 of the highest (1442.5–1445), "larger AoA" in 4/75 and 38/75 — the widened gauge
//! frees the trailing wheelset from the low rail's gauge corner, which turns the bogie
//! further (larger AoA) but leaves its low-rail contact with an adhesion zone.
//! 3 and 8: 47 and 16 sets, 0 together; 3 and 4: 2 together; 6/7 and 8: 0 together.
//! The soft-bogie trends 6 and 7 are out of reach rather than exclusive: the stiff/soft AoA
//! ratio is ≥ 3.6 in every set (median 12.6 for zone boundaries 0.39–0.455 rad, ≥ 43 above
//! 0.52 rad where the soft wheelsets run radially), set by the zone boundary (ρ −0.85) and
//! kx (ρ +0.24). Other rank correlations above 0.4: trend 1 with wheelbase (+0.56) and
//! gauge (−0.48); 2 with axle load (−0.60); 3 with wheelbase (−0.46), axle load (+0.49) and
//! kx (−0.45); 5 with kx (−0.45); 8 and 9 with the zone boundary (−0.65 / +0.61); 10 with
//! kx (−0.40) and the boundary (−0.45). Unsprung mass, frame mass, the sprung centre of
//! gravity and the car-body support distance matter little (|ρ| ≤ 0.13). So the preset is
//! not changed (a set that passes all trends does not exist in the documented ranges).
//!
//! Repeat with another hypercube (`--sets 100 --seed 2`, 583 s): 94/100 converge fully, 0
//! pass all trends (at most 6, 2 sets); trends 4 / 5 pass 27 / 25 sets, 0 together again;
//! 3 with 8: 0; 3 with 4: 1; trend 6 (soft AoA ratio ≈ 3): 0 sets.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use super::curving::{
    Bogie, CurvingCase, CurvingSolution, FrictionZones, RailSide, solve_with_fallback,
};
use crate::engine::geometry::ContactGeometry;

/// Number of searched parameters.
pub const N_PARAMS: usize = 11;

/// One searched parameter: its documented range, the current preset value and the source.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ParameterRange {
    pub name: &'static str,
    pub unit: &'static str,
    pub low: f64,
    pub high: f64,
    /// Value of the preset before this search (`Bogie::c20_like`, 1435 mm, 0.39 rad).
    pub preset: f64,
    pub source: &'static str,
}

/// Index of each parameter in [`ParameterSet::values`].
pub mod idx {
    pub const WHEELBASE: usize = 0;
    pub const AXLE_LOAD: usize = 1;
    pub const UNSPRUNG: usize = 2;
    pub const FRAME: usize = 3;
    pub const KX: usize = 4;
    pub const KY: usize = 5;
    pub const CG_HEIGHT: usize = 6;
    pub const SECONDARY_KX: usize = 7;
    pub const SUPPORT_SEMI: usize = 8;
    pub const GAUGE: usize = 9;
    pub const BOUNDARY: usize = 10;
}

/// The searched parameters (SI units) with their ranges and sources.
pub const PARAMETERS: [ParameterRange; N_PARAMS] = [
    ParameterRange {
        name: "wheelbase",
        unit: "m",
        low: 2.0,
        high: 2.5,
        preset: 2.2,
        source: "presets.md §7 sweep column (typical metro 2.0–2.5 m, §1; FLEXX Metro 3000 2.5 m)",
    },
    ParameterRange {
        name: "axle_load",
        unit: "kg",
        low: 8_400.0,
        high: 12_300.0,
        preset: 10_000.0,
        source: "presets.md §7 sweep column: tare 8.4 t to crush-loaded 12.3 t [C]",
    },
    ParameterRange {
        name: "unsprung_mass",
        unit: "kg",
        low: 1_200.0,
        high: 1_600.0,
        preset: 1_400.0,
        source: "presets.md §7 sweep column [U]",
    },
    ParameterRange {
        name: "frame_mass",
        unit: "kg",
        low: 1_500.0,
        high: 2_500.0,
        preset: 2_000.0,
        source: "presets.md §7 sweep column [U]",
    },
    ParameterRange {
        name: "primary_kx",
        unit: "N/m",
        low: 5.0e6,
        high: 20.0e6,
        preset: 12.0e6,
        source: "no C20 value (presets.md §1). Rubber chevron/conical primary springs are 5–20× \
                 stiffer longitudinally than vertically (kz 1.0 MN/m, §7) [U]; the one 3-D \
                 parameter file reached (a high-speed coach, k_px/2 = 7.25 MN/m per axlebox) \
                 lies inside [V analogue]",
    },
    ParameterRange {
        name: "primary_ky",
        unit: "N/m",
        low: 3.0e6,
        high: 9.0e6,
        preset: 6.0e6,
        source: "no C20 value. Same coach file k_py/2 = 3.75 MN/m per axlebox [V analogue]; \
                 chevron springs ky ≈ kx/2 (preset 6 MN/m) [U]; range 3–9 MN/m",
    },
    ParameterRange {
        name: "sprung_cg_height",
        unit: "m",
        low: 1.2,
        high: 1.8,
        preset: 1.5,
        source: "floor 1.15 m (presets.md §1 [V]) plus body structure and standing \
                 passengers: 1.2–1.8 m above the rails [U]",
    },
    ParameterRange {
        name: "secondary_kx",
        unit: "N/m",
        low: 0.05e6,
        high: 0.20e6,
        preset: 0.10e6,
        source: "air-spring shear stiffness per spring: coach file k_sx/2 = 0.104 MN/m [V \
                 analogue]; ≈ 1/3 of the air spring's vertical 0.3–0.5 MN/m (§1) gives \
                 0.10–0.17 [U]; range 0.05–0.20 MN/m",
    },
    ParameterRange {
        name: "bogie_centre_semi_distance",
        unit: "m",
        low: 5.5,
        high: 6.5,
        preset: 6.0,
        source: "half of the 11–13 m bogie-centre estimate (presets.md §1 [C/U]; C30 11 m [V])",
    },
    ParameterRange {
        name: "track_gauge",
        unit: "m",
        low: 1.435,
        high: 1.445,
        preset: 1.435,
        source: "nominal 1435 mm to the EisbBBV §12(4) widening of curves below 125 m \
                 (1445 mm, a [V] analogue); SL's value unknown [U]",
    },
    ParameterRange {
        name: "gauge_face_boundary",
        unit: "rad",
        low: 0.39,
        high: 0.65,
        preset: 0.39,
        source: "middle of the ±0.15 rad crown → lubricated gauge-face blend: from 0.39 (blend \
                 starts at the BV50 R13 gauge-corner arc, 0.24 rad, so the crown is dry) to \
                 0.65 (the gauge-face value is reached by 0.80 rad, where S1002 flange \
                 contacts begin, so the lubricated 0.1 covers every flange contact)",
    },
];

/// One candidate: a value per [`PARAMETERS`] entry (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ParameterSet {
    pub values: [f64; N_PARAMS],
}

impl ParameterSet {
    /// The preset's values before this search.
    pub fn preset() -> Self {
        Self {
            values: PARAMETERS.map(|p| p.preset),
        }
    }

    /// From coordinates in the unit cube (0 → low end, 1 → high end of each range).
    pub fn from_unit(u: &[f64; N_PARAMS]) -> Self {
        let mut values = [0.0; N_PARAMS];
        for (k, p) in PARAMETERS.iter().enumerate() {
            values[k] = p.low + (p.high - p.low) * u[k];
        }
        Self { values }
    }

    /// Each value scaled to [−1, 1] over its range (0 at the range centre).
    pub fn centred(&self) -> [f64; N_PARAMS] {
        let mut c = [0.0; N_PARAMS];
        for (k, p) in PARAMETERS.iter().enumerate() {
            c[k] = 2.0 * (self.values[k] - p.low) / (p.high - p.low) - 1.0;
        }
        c
    }

    /// Euclidean norm of [`Self::centred`]: the selection rule among passing sets (the one
    /// closest to the centres of the documented ranges).
    pub fn distance_from_centre(&self) -> f64 {
        self.centred().iter().map(|c| c * c).sum::<f64>().sqrt()
    }

    /// The bogie: `Bogie::c20_like` with this set's values.
    pub fn bogie(&self) -> Bogie {
        let v = &self.values;
        let mut b = Bogie::c20_like();
        b.semi_wheelbase_m = v[idx::WHEELBASE] / 2.0;
        b.axle_load_kg = v[idx::AXLE_LOAD];
        b.wheelset_mass_kg = v[idx::UNSPRUNG];
        b.frame_mass_kg = v[idx::FRAME];
        b.primary_kx_n_per_m = v[idx::KX];
        b.primary_ky_n_per_m = v[idx::KY];
        b.sprung_cg_height_m = v[idx::CG_HEIGHT];
        b.secondary_kx_n_per_m = v[idx::SECONDARY_KX];
        b.bogie_centre_semi_distance_m = v[idx::SUPPORT_SEMI];
        b
    }

    /// A case on this set's track (gauge, zone boundary) at µ on the dry zones.
    pub fn case(&self, radius_m: f64, speed_km_h: f64, mu: f64) -> CurvingCase {
        let mut c = CurvingCase::new(radius_m, speed_km_h / 3.6);
        c.gauge_override_m = Some(self.values[idx::GAUGE]);
        c.friction = FrictionZones {
            gauge_face_min_contact_angle_rad: self.values[idx::BOUNDARY],
            ..FrictionZones::dry(mu)
        };
        c
    }
}

/// Errors of the search set-up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConsistencyError {
    #[error("{field} = {value} outside the allowed range {range}")]
    OutOfRange {
        field: &'static str,
        value: f64,
        range: &'static str,
    },
}

/// Largest number of sets of one search (each costs 9 curving solves).
pub const MAX_SETS: usize = 20_000;

/// A Latin hypercube of `n` sets over [`PARAMETERS`] (McKay, Beckman & Conover 1979): each
/// range is cut into `n` equal strata and every stratum holds exactly one set per
/// parameter; the strata are paired by independent random permutations and the point is
/// uniform within its stratum. Seeded ChaCha8: the same (n, seed) gives the same sets.
pub fn latin_hypercube(n: usize, seed: u64) -> Result<Vec<ParameterSet>, ConsistencyError> {
    if n == 0 || n > MAX_SETS {
        return Err(ConsistencyError::OutOfRange {
            field: "sets",
            value: n as f64,
            range: "1..=20000",
        });
    }
    Ok(unit_latin_hypercube(n, N_PARAMS, seed)
        .iter()
        .map(|u| {
            let mut cube = [0.0; N_PARAMS];
            cube.copy_from_slice(u);
            ParameterSet::from_unit(&cube)
        })
        .collect())
}

/// `n` points of a Latin hypercube in the unit cube of `dims` dimensions (the construction of
/// [`latin_hypercube`]): per dimension a seeded random permutation of the `n` strata and a
/// uniform point in each. Dimension k draws its permutation and offsets before dimension
/// k + 1, so the first `dims` coordinates do not depend on how many follow.
pub fn unit_latin_hypercube(n: usize, dims: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut unit = vec![vec![0.0; dims]; n];
    for k in 0..dims {
        let mut perm: Vec<usize> = (0..n).collect();
        for i in (1..n).rev() {
            let j = rng.random_range(0..=i);
            perm.swap(i, j);
        }
        for (i, u) in unit.iter_mut().enumerate() {
            u[k] = (perm[i] as f64 + rng.random::<f64>()) / n as f64;
        }
    }
    unit
}

/// The thesis curving trends (criteria in the module doc).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Trend {
    LeadingAttacksTrailingRadial,
    LeadingSlidesBothRailsR125,
    LowRailSlidingLimit,
    FrictionModifierSlidesAll,
    FrictionModifierLargerAoA,
    SoftAoaRatio,
    SoftCutHigh,
    SoftCutLow,
    SoftNoSlidingR100,
    TractionIncreasesAoA,
}

impl Trend {
    pub const ALL: [Trend; 10] = [
        Trend::LeadingAttacksTrailingRadial,
        Trend::LeadingSlidesBothRailsR125,
        Trend::LowRailSlidingLimit,
        Trend::FrictionModifierSlidesAll,
        Trend::FrictionModifierLargerAoA,
        Trend::SoftAoaRatio,
        Trend::SoftCutHigh,
        Trend::SoftCutLow,
        Trend::SoftNoSlidingR100,
        Trend::TractionIncreasesAoA,
    ];

    /// Short label for tables.
    pub fn label(self) -> &'static str {
        match self {
            Trend::LeadingAttacksTrailingRadial => "lead_aoa_trail_radial",
            Trend::LeadingSlidesBothRailsR125 => "lead_slides_both_r125",
            Trend::LowRailSlidingLimit => "low_slide_limit_150",
            Trend::FrictionModifierSlidesAll => "mu03_all_slide",
            Trend::FrictionModifierLargerAoA => "mu03_larger_aoa",
            Trend::SoftAoaRatio => "soft_aoa_ratio_3",
            Trend::SoftCutHigh => "soft_cut_high_69",
            Trend::SoftCutLow => "soft_cut_low_35",
            Trend::SoftNoSlidingR100 => "soft_no_slide_r100",
            Trend::TractionIncreasesAoA => "traction_larger_aoa",
        }
    }

    /// What the metric of [`TrendOutcome`] is.
    pub fn metric_label(self) -> &'static str {
        match self {
            Trend::LeadingAttacksTrailingRadial => "leading AoA (mrad)",
            Trend::LeadingSlidesBothRailsR125 => "smaller full-slip ratio",
            Trend::LowRailSlidingLimit => "largest sliding R (m)",
            Trend::FrictionModifierSlidesAll => "smallest full-slip ratio",
            Trend::FrictionModifierLargerAoA => "AoA(0.3) - AoA(0.6) (mrad)",
            Trend::SoftAoaRatio => "stiff/soft AoA",
            Trend::SoftCutHigh => "high-rail Fη cut (%)",
            Trend::SoftCutLow => "low-rail Fη cut (%)",
            Trend::SoftNoSlidingR100 => "largest full-slip ratio",
            Trend::TractionIncreasesAoA => "AoA(10.5 kNm) - AoA(0) (mrad)",
        }
    }
}

/// Pass/fail of one trend for one set.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TrendOutcome {
    pub trend: Trend,
    /// `None`: a solve it needs did not converge (counted as not passing).
    pub pass: Option<bool>,
    /// The physical number of the criterion ([`Trend::metric_label`]); NaN if not converged.
    pub metric: f64,
    /// Signed margin, > 0 when passing (module doc); NaN if not converged.
    pub margin: f64,
}

impl TrendOutcome {
    fn of(trend: Trend, metric: f64, margin: f64) -> Self {
        Self {
            trend,
            pass: Some(margin > 0.0),
            metric,
            margin,
        }
    }

    fn failed(trend: Trend) -> Self {
        Self {
            trend,
            pass: None,
            metric: f64::NAN,
            margin: f64::NAN,
        }
    }

    pub fn passed(&self) -> bool {
        self.pass == Some(true)
    }
}

/// The curving cases of one evaluation: (tag, radius m, speed km/h, µ, kx scale, traction N·m).
pub const CASES: [(&str, f64, f64, f64, f64, f64); 9] = [
    ("stiff_r125", 125.0, 32.5, 0.6, 1.0, 0.0),
    ("mu03_r125", 125.0, 32.5, 0.3, 1.0, 0.0),
    ("soft_r125", 125.0, 32.5, 0.6, 0.01, 0.0),
    ("traction_r125", 125.0, 32.5, 0.6, 1.0, 10.5e3),
    ("stiff_r100", 100.0, 30.0, 0.6, 1.0, 0.0),
    ("stiff_r150", 150.0, 35.0, 0.6, 1.0, 0.0),
    ("stiff_r175", 175.0, 37.5, 0.6, 1.0, 0.0),
    ("stiff_r200", 200.0, 40.0, 0.6, 1.0, 0.0),
    ("soft_r100", 100.0, 30.0, 0.6, 0.01, 0.0),
];

/// Everything evaluated for one set.
#[derive(Debug, Clone, Serialize)]
pub struct SetEvaluation {
    pub set: ParameterSet,
    pub outcomes: [TrendOutcome; 10],
    /// Per [`CASES`] entry: the error text of a solve that failed.
    pub failures: Vec<(&'static str, String)>,
    /// Newton iterations of all converged solves.
    pub iterations: usize,
    /// Numbers reported beside the criteria (not used for pass/fail): (name, value).
    pub diagnostics: Vec<(&'static str, f64)>,
}

impl SetEvaluation {
    pub fn passes_all(&self) -> bool {
        self.outcomes.iter().all(TrendOutcome::passed)
    }
}

const LOADED_N: f64 = 1e3;

fn loaded(s: &CurvingSolution) -> impl Iterator<Item = &super::curving::ContactResult> {
    s.wheelsets
        .iter()
        .flat_map(|w| w.contacts.iter())
        .filter(|c| c.normal_force_n > LOADED_N)
}

fn main_ratio(s: &CurvingSolution, w: usize, rail: RailSide) -> f64 {
    s.wheelsets[w]
        .contacts
        .iter()
        .filter(|c| c.rail == rail)
        .max_by(|a, b| a.normal_force_n.total_cmp(&b.normal_force_n))
        .map_or(0.0, |c| c.full_slip_ratio)
}

fn aoa_mrad(s: &CurvingSolution, w: usize) -> f64 {
    s.wheelsets[w].angle_of_attack_rad * 1e3
}

/// Solves the [`CASES`] for `set` on `geometry` (S1002/BV50 1:40 for the thesis) and
/// evaluates every [`Trend`]. Each solve is [`solve_with_fallback`] with the set's own
/// stiff bogie as the continuation reference. Deterministic.
pub fn evaluate(set: &ParameterSet, geometry: &ContactGeometry) -> SetEvaluation {
    let stiff = set.bogie();
    let mut failures = Vec::new();
    let mut iterations = 0;
    let sols: Vec<Option<CurvingSolution>> = CASES
        .iter()
        .map(|&(tag, r, v, mu, scale, m)| {
            let mut b = stiff.clone();
            b.primary_kx_n_per_m *= scale;
            let mut c = set.case(r, v, mu);
            c.traction_moment_nm = m;
            match solve_with_fallback(&b, geometry, &c, &stiff) {
                Ok(s) => {
                    iterations += s.iterations;
                    Some(s)
                }
                Err(e) => {
                    failures.push((tag, e.to_string()));
                    None
                }
            }
        })
        .collect();
    let get = |k: usize| sols[k].as_ref();
    let outcomes = Trend::ALL.map(|t| outcome(t, &get).unwrap_or(TrendOutcome::failed(t)));
    let mut diagnostics = Vec::new();
    for (name, k, w) in [
        ("stiff_r125_lead_aoa_mrad", 0, 0),
        ("stiff_r125_trail_aoa_mrad", 0, 1),
        ("mu03_r125_lead_aoa_mrad", 1, 0),
        ("soft_r125_lead_aoa_mrad", 2, 0),
        ("traction_r125_lead_aoa_mrad", 3, 0),
        ("soft_r100_lead_aoa_mrad", 8, 0),
    ] {
        diagnostics.push((name, get(k).map_or(f64::NAN, |s| aoa_mrad(s, w))));
    }
    // The soft bogie at R = 100 m read only on the low rail / only on dry-zone contacts
    // (a post-hoc reading of "no full sliding", not a criterion).
    let soft100 = get(8);
    diagnostics.push((
        "soft_r100_low_rail_max_full_slip_ratio",
        soft100.map_or(f64::NAN, |s| {
            loaded(s)
                .filter(|c| c.rail == RailSide::Low)
                .map(|c| c.full_slip_ratio)
                .fold(0.0, f64::max)
        }),
    ));
    diagnostics.push((
        "soft_r100_crown_zone_max_full_slip_ratio",
        soft100.map_or(f64::NAN, |s| {
            loaded(s)
                .filter(|c| c.zone == super::curving::Zone::Crown)
                .map(|c| c.full_slip_ratio)
                .fold(0.0, f64::max)
        }),
    ));
    SetEvaluation {
        set: *set,
        outcomes,
        failures,
        iterations,
        diagnostics,
    }
}

fn outcome<'a>(
    t: Trend,
    get: &dyn Fn(usize) -> Option<&'a CurvingSolution>,
) -> Option<TrendOutcome> {
    let (s125, fm, soft, tr) = (get(0), get(1), get(2), get(3));
    Some(match t {
        Trend::LeadingAttacksTrailingRadial => {
            let s = s125?;
            let (lead, trail) = (aoa_mrad(s, 0), aoa_mrad(s, 1));
            let fx = s.wheelsets[1]
                .contacts
                .iter()
                .filter(|c| c.normal_force_n > LOADED_N)
                .map(|c| c.force_longitudinal_n.abs() / c.normal_force_n)
                .fold(0.0, f64::max);
            let m = ((lead - 5.0) / 5.0)
                .min(1.0 - trail.abs() / (0.15 * lead.max(1e-9)))
                .min(fx / 0.3 - 1.0);
            TrendOutcome::of(t, lead, m)
        }
        Trend::LeadingSlidesBothRailsR125 => {
            let s = s125?;
            let r = main_ratio(s, 0, RailSide::High).min(main_ratio(s, 0, RailSide::Low));
            TrendOutcome::of(t, r, r - 1.0)
        }
        Trend::LowRailSlidingLimit => {
            let ratio = |k: usize| get(k).map(|s| main_ratio(s, 0, RailSide::Low));
            let (r100, r125, r150, r175, r200) =
                (ratio(4)?, ratio(0)?, ratio(5)?, ratio(6)?, ratio(7)?);
            let limit = [(100.0, r100), (125.0, r125), (150.0, r150), (175.0, r175)]
                .iter()
                .chain([(200.0, r200)].iter())
                .filter(|(_, r)| *r >= 1.0)
                .map(|(rad, _)| *rad)
                .fold(0.0, f64::max);
            let m = (r100 - 1.0).min(r125 - 1.0).min(1.0 - r175).min(1.0 - r200);
            TrendOutcome::of(t, limit, m)
        }
        Trend::FrictionModifierSlidesAll => {
            let r = loaded(fm?)
                .map(|c| c.full_slip_ratio)
                .fold(f64::INFINITY, f64::min);
            TrendOutcome::of(t, r, r - 1.0)
        }
        Trend::FrictionModifierLargerAoA => {
            let d = aoa_mrad(fm?, 0) - aoa_mrad(s125?, 0);
            TrendOutcome::of(t, d, d - 0.1)
        }
        Trend::SoftAoaRatio => {
            let (a0, a1) = (aoa_mrad(s125?, 0), aoa_mrad(soft?, 0));
            let ratio = if a1 > 1e-6 { a0 / a1 } else { f64::INFINITY };
            let m = if ratio.is_finite() && ratio > 0.0 {
                1.5f64.ln() - (ratio / 3.0).ln().abs()
            } else {
                f64::NEG_INFINITY
            };
            TrendOutcome::of(t, ratio, m)
        }
        Trend::SoftCutHigh | Trend::SoftCutLow => {
            let (rail, target) = if t == Trend::SoftCutHigh {
                (RailSide::High, 69.0)
            } else {
                (RailSide::Low, 35.0)
            };
            let (a, b) = (
                s125?.wheelsets[0].lateral_creep_force_n(rail),
                soft?.wheelsets[0].lateral_creep_force_n(rail),
            );
            let cut = 100.0 * (1.0 - b.abs() / a.abs());
            TrendOutcome::of(t, cut, 15.0 - (cut - target).abs())
        }
        Trend::SoftNoSlidingR100 => {
            let r = loaded(get(8)?)
                .map(|c| c.full_slip_ratio)
                .fold(0.0, f64::max);
            TrendOutcome::of(t, r, 1.0 - r)
        }
        Trend::TractionIncreasesAoA => {
            let d = aoa_mrad(tr?, 0) - aoa_mrad(s125?, 0);
            TrendOutcome::of(t, d, d - 0.1)
        }
    })
}

/// Spearman's rank correlation of `x` and `y` (average ranks for ties; NaN pairs dropped).
/// NaN if fewer than 3 pairs remain or a variable is constant.
pub fn spearman(x: &[f64], y: &[f64]) -> f64 {
    let pairs: Vec<(f64, f64)> = x
        .iter()
        .zip(y)
        .filter(|(a, b)| !a.is_nan() && !b.is_nan())
        .map(|(a, b)| (*a, *b))
        .collect();
    if pairs.len() < 3 {
        return f64::NAN;
    }
    let rx = ranks(&pairs.iter().map(|p| p.0).collect::<Vec<_>>());
    let ry = ranks(&pairs.iter().map(|p| p.1).collect::<Vec<_>>());
    pearson(&rx, &ry)
}

fn ranks(v: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..v.len()).collect();
    order.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
    let mut r = vec![0.0; v.len()];
    let mut i = 0;
    while i < order.len() {
        let mut j = i;
        while j + 1 < order.len() && v[order[j + 1]] == v[order[i]] {
            j += 1;
        }
        let avg = (i + j) as f64 / 2.0 + 1.0;
        for &o in &order[i..=j] {
            r[o] = avg;
        }
        i = j + 1;
    }
    r
}

fn pearson(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx).powi(2);
        syy += (b - my).powi(2);
    }
    if sxx == 0.0 || syy == 0.0 {
        return f64::NAN;
    }
    sxy / (sxx * syy).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Latin hypercube property (McKay et al. 1979): for every parameter, each of the n
    /// strata holds exactly one set; values inside the ranges; same seed → same sets.
    #[test]
    fn latin_hypercube_fills_every_stratum_once() {
        let n = 37;
        let sets = latin_hypercube(n, 7).expect("lhs");
        for (k, p) in PARAMETERS.iter().enumerate() {
            let mut seen = vec![0usize; n];
            for s in &sets {
                let u = (s.values[k] - p.low) / (p.high - p.low);
                assert!(
                    (0.0..1.0).contains(&u),
                    "{}: {} outside range",
                    p.name,
                    s.values[k]
                );
                seen[(u * n as f64) as usize] += 1;
            }
            assert!(seen.iter().all(|&c| c == 1), "{}: strata {seen:?}", p.name);
        }
        assert_eq!(
            sets,
            latin_hypercube(n, 7).expect("lhs"),
            "not deterministic"
        );
        assert_ne!(sets, latin_hypercube(n, 8).expect("lhs"), "seed ignored");
        assert!(latin_hypercube(0, 1).is_err());
    }

    /// Spearman's ρ: 1 for any monotone increasing map, −1 for decreasing, ties averaged
    /// (x = [1, 2, 2, 3] against itself gives 1).
    #[test]
    fn spearman_of_monotone_maps() {
        let x: Vec<f64> = (0..20).map(|i| i as f64).collect();
        let up: Vec<f64> = x.iter().map(|v| v.powi(3) + 1.0).collect();
        let down: Vec<f64> = x.iter().map(|v| (-v).exp()).collect();
        assert!((spearman(&x, &up) - 1.0).abs() < 1e-12);
        assert!((spearman(&x, &down) + 1.0).abs() < 1e-12);
        let t = [1.0, 2.0, 2.0, 3.0];
        assert!((spearman(&t, &t) - 1.0).abs() < 1e-12);
        assert!(spearman(&[1.0, 1.0, 1.0], &[1.0, 2.0, 3.0]).is_nan());
    }

    /// The preset values lie inside their own documented ranges.
    #[test]
    fn preset_inside_ranges() {
        for p in PARAMETERS {
            assert!(
                p.low < p.high && (p.low..=p.high).contains(&p.preset),
                "{}",
                p.name
            );
        }
        let b = ParameterSet::preset().bogie();
        assert_eq!(
            b,
            Bogie::c20_like(),
            "preset set must rebuild the preset bogie"
        );
    }
}
