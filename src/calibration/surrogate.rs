//! The fast spectral growth surrogate used by the calibration statistics (CALIBRATION.md §6.1 (i)).
//!
//! Owns: the analytic model `L[b,k]` of 1/3-octave roughness levels at the campaign days, the
//! closed library of candidate effects as modifiers of it (CALIBRATION.md §4.3), and their
//! parameter bounds and null values. Must not: do IO, read clocks, or depend on the time-domain
//! engine (the real engine is used for final refits once its effects registry exists).
//!
//! Model (per band b, wavelength λ_b, speed v):
//! - growth rate in dB/day `G(λ) = S · k · τ · F(λ) · [μ · (Σ_m a_m R_m(v/λ) + w_t Σ_m a_m t_m R_m(v/λ)) − D]`
//!   where `R_m(f) = 1 / (1 + Q²)`, `Q = (f/f_m − f_m/f) / (2ζ_m)` is a resonance of the
//!   growth transfer function at mode m (wheelset bending modes, P2, pinned-pinned), `S` the
//!   peak growth rate scaled as 1/R (thesis, "growth rate inversely proportional to curve
//!   radius"), `k` the wear-coefficient factor, `τ` the traffic factor, `μ` the friction
//!   proxy factor (friction drives the resonant wear, not the broadband wear-off `D`), and `F`
//!   the wavelength filters of the effects. `G` is averaged over the band in ln λ and over the
//!   passage-speed distribution (speed spread).
//! - amplitude `A = 10^{L/20}` µm integrated from day 0 by explicit Euler blocks
//!   `A ← A·(1 + g·Δt·max(0, 1 − A/A_sat))` for growing bands (a band already above the
//!   saturation amplitude stops growing; it does not decay), g = G/8.686 (CALIBRATION.md §6.1: `L = L0 + 8.686·β·N`
//!   with a logistic cap), the block length bounded so that `|g|·Δt ≤ max_block_fraction`,
//!   like the engine's bounded wear step (DESIGN.md §3.7). The block length is the numerical
//!   setting the numerical gate (CALIBRATION.md §5.5) halves.
//!
//! Simplification (documented): the band rate is the mean of the rates inside the band, not the
//! rate of the band energy; phase is not modelled (no registered profiles).

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::error::CalibrationError;

/// dB per neper of amplitude: 20/ln 10.
pub const DB_PER_NEPER: f64 = 8.685_889_638_065_037;

/// The closed library of candidate effects (CALIBRATION.md §4.3). Names follow the engine's
/// effects registry (`engine/effects.rs` on the growth branch) where it has the effect;
/// `lateral_wander` and `discrete_support` have no registry entry yet.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize, Hash)]
#[serde(rename_all = "snake_case")]
pub enum EffectId {
    ContactFilter,
    #[serde(rename = "lateral_wander")]
    ContactPointShift,
    NonSteadyContact,
    #[serde(rename = "slip_velocity_friction")]
    VelocityDependentFriction,
    PlasticFlow,
    #[serde(rename = "traffic_speed_spread")]
    SpeedSpread,
    DiscreteSupport,
    RailPadStiffness,
    TrailingWheelset,
    #[serde(rename = "wear_regimes")]
    WearRegime,
}

impl EffectId {
    pub const ALL: [EffectId; 10] = [
        EffectId::ContactFilter,
        EffectId::ContactPointShift,
        EffectId::NonSteadyContact,
        EffectId::VelocityDependentFriction,
        EffectId::PlasticFlow,
        EffectId::SpeedSpread,
        EffectId::DiscreteSupport,
        EffectId::RailPadStiffness,
        EffectId::TrailingWheelset,
        EffectId::WearRegime,
    ];

    /// Registry name (snake_case, as in DESIGN.md §3.8 / §7).
    pub fn name(self) -> &'static str {
        self.spec().name
    }

    pub fn from_name(s: &str) -> Option<EffectId> {
        EffectId::ALL.iter().copied().find(|e| e.name() == s)
    }

    /// Index of the first parameter slot of this effect in [`EffectParams`].
    pub fn slot(self) -> usize {
        match self {
            EffectId::ContactFilter => 0,
            EffectId::ContactPointShift => 1,
            EffectId::NonSteadyContact => 2,
            EffectId::VelocityDependentFriction => 3,
            EffectId::PlasticFlow => 4,
            EffectId::SpeedSpread => 5,
            EffectId::DiscreteSupport => 6,
            EffectId::RailPadStiffness => 7,
            EffectId::TrailingWheelset => 8,
            EffectId::WearRegime => 9,
        }
    }

    pub fn spec(self) -> &'static EffectSpec {
        &CATALOGUE[self.slot()]
    }
}

/// One bounded effect parameter.
#[derive(Debug, Clone, Serialize)]
pub struct ParamSpec {
    pub name: &'static str,
    pub unit: &'static str,
    /// Value at which the effect is absent.
    pub null: f64,
    /// Physically plausible range (validated; refits are bounded to it).
    pub lo: f64,
    pub hi: f64,
    /// Probe step of the secant signature (CALIBRATION.md §4.3 parameterisation rule).
    pub probe: f64,
}

/// One library entry: parameters, null and the heuristic signature (not evidence).
#[derive(Debug, Clone, Serialize)]
pub struct EffectSpec {
    pub name: &'static str,
    pub description: &'static str,
    /// The screened parameter (first slot) and, for the regime, the onset day (refit on a grid).
    pub param: ParamSpec,
    /// true: admissible only on one side of the null (φ ≥ null).
    pub one_sided: bool,
    pub expected_signature: &'static str,
    pub discriminator: &'static str,
    pub anchor: &'static str,
}

/// Number of parameter slots (one per effect, plus the regime onset day).
pub const N_SLOTS: usize = 11;
/// Slot of the wear-regime onset day [day].
pub const REGIME_ONSET_SLOT: usize = 10;

/// Reference contact semi-axis along rolling a0 = 6 mm (Hertz ellipse of the C20 wheel on BV50
/// at 49 kN, reference/presets.md §7 order of magnitude).
pub const CONTACT_SEMI_AXIS_M: f64 = 0.006;
/// Lateral-wander reference σ0 = 5 mm: wander of this size halves the resonant peaks
/// (order of the contact width; MDPI tram lateral-positioning study, CALIBRATION.md §4.3).
pub const WANDER_REF_MM2: f64 = 25.0;

pub static CATALOGUE: [EffectSpec; 10] = [
    EffectSpec {
        name: "contact_filter",
        description: "finite contact patch averages the irregularity: short-wavelength growth attenuated as exp(-y²/4 - y⁴/192), y² = φ x², x = 2π a0/λ (4th-order fit of the patch average (2J1(y)/y)²)",
        param: ParamSpec {
            name: "patch_scale_sq",
            unit: "(a/a0)^2",
            null: 0.0,
            lo: 0.0,
            hi: 4.0,
            probe: 0.2,
        },
        one_sided: true,
        expected_signature: "short-λ growth reduced; attenuation rises as λ approaches the contact length; speed-independent",
        discriminator: "no phase lag; independent of creepage",
        anchor: "Ford & Thompson 2006; ISVR TM 907",
    },
    EffectSpec {
        name: "lateral_wander",
        description: "lateral wander of the contact point spreads wear across the head: resonant peaks reduced by 1/(1+0.5σ²/σ0²) and broadened by (1+σ²/σ0²)",
        param: ParamSpec {
            name: "wander_variance",
            unit: "mm^2",
            null: 0.0,
            lo: 0.0,
            hi: 100.0,
            probe: 5.0,
        },
        one_sided: true,
        expected_signature: "reduced and broadened peaks, near-uniform level reduction",
        discriminator: "changes with lateral contact position; compare measured vs simulated track line",
        anchor: "Andersson & Johansson 2004; MDPI tram lateral positioning",
    },
    EffectSpec {
        name: "non_steady_contact",
        description: "transient tangential contact: amplitude reduction exp(-φ x/2) at short λ and growth peaks shifted to longer λ (f·(1+0.1φ))",
        param: ParamSpec {
            name: "relaxation_scale",
            unit: "a0",
            null: 0.0,
            lo: 0.0,
            hi: 2.0,
            probe: 0.1,
        },
        one_sided: true,
        expected_signature: "amplitude reduction and phase lag at short λ, peak shifted to longer λ",
        discriminator: "pattern migration (phase) in registered profiles",
        anchor: "Gross-Thebing; Baeza 2008; Afferrante & Ciavarella",
    },
    EffectSpec {
        name: "slip_velocity_friction",
        description: "falling friction characteristic lowers the damping of laterally coupled modes: ζ/(1+2φ·lat), a·(1+φ·lat)",
        param: ParamSpec {
            name: "falling_slope",
            unit: "-dμ/dlnγ",
            null: 0.0,
            lo: 0.0,
            hi: 0.5,
            probe: 0.025,
        },
        one_sided: true,
        expected_signature: "enhanced, sharper growth at self-excited (lateral) modes",
        discriminator: "responds to friction-modifier state; season/weather",
        anchor: "Eadie et al.; Torstensson & Schilke",
    },
    EffectSpec {
        name: "plastic_flow",
        description: "amplitude saturation: logistic cap 1/A_sat on the growing amplitude (φ = 1 µm / r_sat)",
        param: ParamSpec {
            name: "inverse_saturation_amplitude",
            unit: "1/um",
            null: 0.0,
            lo: 0.0,
            hi: 1.0,
            probe: 0.02,
        },
        one_sided: true,
        expected_signature: "growth slows once the band level is high; strongest bands first; concave L(N)",
        discriminator: "amplitude-dependent, band-selective time curvature",
        anchor: "Torstensson & Nielsen 2009; Grassie & Kalousek",
    },
    EffectSpec {
        name: "traffic_speed_spread",
        description: "traffic speed spread: growth averaged over normal passing speeds of relative variance φ = (σ_v/v)² (CV²), as the engine's traffic_speed_spread",
        param: ParamSpec {
            name: "speed_cv_squared",
            unit: "1",
            null: 0.0,
            lo: 0.0,
            hi: 0.09,
            probe: 0.005,
        },
        one_sided: true,
        expected_signature: "frequency-fixed peaks smeared in log λ, width ∝ CV; lower peak growth",
        discriminator: "width scales with the measured speed CV",
        anchor: "Nielsen 2003; Grassie 2009",
    },
    EffectSpec {
        name: "discrete_support",
        description: "discrete sleeper support: pinned-pinned growth peak of weight 1.5φ at λ = v/f_pp",
        param: ParamSpec {
            name: "discreteness",
            unit: "1",
            null: 0.0,
            lo: 0.0,
            hi: 1.0,
            probe: 0.05,
        },
        one_sided: true,
        expected_signature: "growth peak at λ = v/f_pp; modulation at sleeper spacing",
        discriminator: "amplitude higher on the approach to sleepers",
        anchor: "Nielsen 2003; Sheng et al. 2006",
    },
    EffectSpec {
        name: "rail_pad_stiffness",
        description: "pad stiffness log-ratio: P2 frequency ×exp(φ/2), magnitude ×exp(−0.3φ), pinned-pinned ×exp(0.1φ)",
        param: ParamSpec {
            name: "log_pad_stiffness_ratio",
            unit: "ln(k/k0)",
            null: 0.0,
            lo: -1.5,
            hi: 1.5,
            probe: 0.1,
        },
        one_sided: false,
        expected_signature: "shift of P2 / pinned-pinned peaks in λ and magnitude change",
        discriminator: "continuous frequency shift without spatial modulation",
        anchor: "Correa et al. 2011; Zhang et al. 2021",
    },
    EffectSpec {
        name: "trailing_wheelset",
        description: "trailing wheelset adds w·β_trail with a different mode mix (antisymmetric mode stronger)",
        param: ParamSpec {
            name: "trailing_weight",
            unit: "1",
            null: 0.0,
            lo: 0.0,
            hi: 1.0,
            probe: 0.05,
        },
        one_sided: true,
        expected_signature: "extra growth; changed ratio between mode peaks (5 vs 8 cm)",
        discriminator: "peak-ratio change with unchanged peak positions",
        anchor: "Torstensson & Schilke; Sheng et al.",
    },
    EffectSpec {
        name: "wear_regimes",
        description: "wear-regime transition: growth rate × k2/k1 = exp(φ) after an onset day (proxy of the Tγ/A threshold)",
        param: ParamSpec {
            name: "log_wear_ratio",
            unit: "ln(k2/k1)",
            null: 0.0,
            lo: -1.5,
            hi: 1.5,
            probe: 0.1,
        },
        one_sided: false,
        expected_signature: "kink/step in growth across many bands at once",
        discriminator: "simultaneous across bands; tied to load/creep state, not amplitude",
        anchor: "Tγ wear-index practice; Braghin et al. 2006",
    },
];

/// One resonance of the growth transfer function.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct Mode {
    pub name: &'static str,
    /// Natural frequency [Hz].
    pub freq_hz: f64,
    /// Effective damping ratio of the growth peak (broader than the 1–2 % modal damping
    /// because the growth peak is the receptance times the contact mechanics).
    pub zeta: f64,
    /// Peak weight (leading wheelset), relative.
    pub weight: f64,
    /// Coupling to lateral creep (0..1), used by velocity-dependent friction.
    pub lateral: f64,
    /// Relative weight in the trailing wheelset's growth.
    pub trailing: f64,
}

/// Mode set of the reference case: wheelset torsion / first symmetric / first antisymmetric
/// bending 80 / 110 / 180 Hz and P2 48 Hz (reference/presets.md §7); the leading wheelset
/// dominates at 110 and 180 Hz (thesis-facts.md "Simulated"). Weights chosen so that the growth
/// band spans 4–14 cm at 30 km/h as in the field (thesis-facts.md "Measured").
pub const REFERENCE_MODES: [Mode; 4] = [
    Mode {
        name: "P2",
        freq_hz: 48.0,
        zeta: 0.25,
        weight: 0.25,
        lateral: 0.0,
        trailing: 1.0,
    },
    Mode {
        name: "torsion",
        freq_hz: 80.0,
        zeta: 0.08,
        weight: 0.3,
        lateral: 0.5,
        trailing: 0.6,
    },
    Mode {
        name: "sym_bending",
        freq_hz: 110.0,
        zeta: 0.07,
        weight: 1.0,
        lateral: 1.0,
        trailing: 0.4,
    },
    Mode {
        name: "antisym_bending",
        freq_hz: 180.0,
        zeta: 0.07,
        weight: 0.9,
        lateral: 1.0,
        trailing: 1.4,
    },
];

/// Pinned-pinned frequency of the reference track, ≈ 860 Hz (reference/presets.md §7).
pub const PINNED_PINNED_HZ: f64 = 860.0;

/// Alternative implementations of some effects, used only for truth generation so that the
/// synthetic truth is not the fitting model (inverse crime, CALIBRATION.md §6.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Implementation {
    /// The library forms (fitting model).
    #[default]
    Library,
    /// Truth forms: Airy contact filter (2J1(x)/x)², finer numerics (4× the speed nodes of the
    /// same normal speed distribution).
    Alternative,
}

/// Numerical settings of the surrogate (halved by the numerical gate).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Numerics {
    /// Maximum relative amplitude change per Euler block, (0, 1]. Default 0.02, like a bounded
    /// wear step (DESIGN.md §3.7).
    pub max_block_fraction: f64,
    /// Speed quadrature nodes ([`normal_midpoint_rule`]), 3..=65. Default 25: against an 801-node
    /// reference over 469 days (test `speed_average_converges_at_the_default_nodes`), 25 nodes
    /// are within 0.04 dB at CV² = 0.05 and 0.09 dB at CV² = 0.08 (17 nodes: 0.51 dB; the former
    /// 9 Gauss–Hermite nodes fired the numerical gate); the refined 49 within 0.01 dB.
    pub speed_nodes: usize,
    /// Quadrature points per 1/3-octave band in ln λ, 2..=32. Default 6.
    pub band_points: usize,
}

impl Default for Numerics {
    fn default() -> Self {
        Numerics {
            max_block_fraction: 0.02,
            speed_nodes: 25,
            band_points: 6,
        }
    }
}

impl Numerics {
    /// Finer settings for the numerical gate: half the block, more nodes.
    pub fn refined(&self) -> Numerics {
        Numerics {
            max_block_fraction: self.max_block_fraction * 0.5,
            speed_nodes: (self.speed_nodes * 2 - 1).min(65),
            band_points: (self.band_points * 2).min(32),
        }
    }
}

/// The scenario as seen by the surrogate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SurrogateConfig {
    /// Nominal speed [m/s].
    pub speed_m_s: f64,
    /// Curve radius [m].
    pub radius_m: f64,
    /// Peak growth-rate scale at R = 120 m and nominal wear, friction and traffic [dB/day]:
    /// 0.13, set so that the 4–14 cm band level rises 10 dB from day 139 to day 300 as in the
    /// Stockholm field data (thesis-facts.md; test `stockholm_band_rises_about_10_db...`).
    pub peak_growth_db_per_day: f64,
    /// Broadband wear-off of the irregularity [dB/day], as a fraction of the peak: 0.1
    /// (friction 0.3 wears off the initial roughness, thesis-facts.md "Simulated").
    pub wear_off_fraction: f64,
    pub modes: Vec<Mode>,
    pub numerics: Numerics,
    pub implementation: Implementation,
}

impl SurrogateConfig {
    /// Stockholm-like reference (R = 120 m, 30 km/h).
    pub fn reference() -> Self {
        SurrogateConfig {
            speed_m_s: 30.0 / 3.6,
            radius_m: 120.0,
            peak_growth_db_per_day: 0.13,
            wear_off_fraction: 0.1,
            modes: REFERENCE_MODES.to_vec(),
            numerics: Numerics::default(),
            implementation: Implementation::Library,
        }
    }
}

/// Base parameters θ (recalibrated first; CALIBRATION.md core idea).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BaseParams {
    /// ln of the wear-coefficient factor k/k0.
    pub ln_wear: f64,
    /// ln of the friction-proxy factor μ/μ0 (scales the resonant growth).
    pub ln_friction: f64,
    /// ln of the traffic factor (passages per day / stated).
    pub ln_traffic: f64,
}

/// Prior of a base parameter: mean and standard deviation of the ln factor.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Prior {
    pub name: &'static str,
    pub mean: f64,
    pub sd: f64,
}

/// Priors of θ: wear coefficient known to a factor ~e (Archard k scatter over an order of
/// magnitude across wear maps), friction proxy to ±40 % (dry 0.6 vs modified 0.3), traffic to
/// ±10 % (timetable counts).
pub const BASE_PRIORS: [Prior; 3] = [
    Prior {
        name: "ln_wear",
        mean: 0.0,
        sd: 1.0,
    },
    Prior {
        name: "ln_friction",
        mean: 0.0,
        sd: 0.4,
    },
    Prior {
        name: "ln_traffic",
        mean: 0.0,
        sd: 0.1,
    },
];

/// Effect parameter slots ([`EffectId::slot`], plus [`REGIME_ONSET_SLOT`]).
pub type EffectParams = [f64; N_SLOTS];

/// Null effect parameters (every effect absent).
pub fn null_effects() -> EffectParams {
    let mut p = [0.0; N_SLOTS];
    for e in EffectId::ALL {
        p[e.slot()] = e.spec().param.null;
    }
    p[REGIME_ONSET_SLOT] = 150.0;
    p
}

/// Full parameter set of one surrogate run.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelParams {
    /// Initial level per band at day 0 [dB re 1 µm].
    pub l0_db: Vec<f64>,
    pub base: BaseParams,
    pub effects: EffectParams,
}

/// Out-of-library modifiers, used only by the synthetic generator (CALIBRATION.md §6.2 T5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct Extras {
    /// Seasonal friction cycle: growth × (1 + amp·sin(2π day/365)).
    pub seasonal_amplitude: f64,
    /// Longitudinal-mode mechanism: an extra resonance at 350 Hz of this weight.
    pub longitudinal_mode_weight: f64,
}

/// Probabilists' Gauss–Hermite nodes and normalised weights (Golub–Welsch).
pub fn gauss_hermite(n: usize) -> (Vec<f64>, Vec<f64>) {
    let n = n.max(1);
    let mut m = nalgebra::DMatrix::<f64>::zeros(n, n);
    for i in 1..n {
        let b = (i as f64).sqrt();
        m[(i, i - 1)] = b;
        m[(i - 1, i)] = b;
    }
    let eig = nalgebra::SymmetricEigen::new(m);
    let mut pairs: Vec<(f64, f64)> = (0..n)
        .map(|i| (eig.eigenvalues[i], eig.eigenvectors[(0, i)].powi(2)))
        .collect();
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let s: f64 = pairs.iter().map(|p| p.1).sum();
    (
        pairs.iter().map(|p| p.0).collect(),
        pairs.iter().map(|p| p.1 / s).collect(),
    )
}

/// Standard-normal quadrature for the speed average: `n` midpoints on ±4 with Gaussian
/// weights (normalised), nodes rescaled so that the discrete variance is exactly 1.
///
/// Why not Gauss–Hermite: the integrand is a resonance `1/(1 + Q²)` of half-width ζ = 0.04–0.1
/// in ln f, sharper than the speed spread itself (σ_ln v = CV up to 0.3); Gauss–Hermite nodes
/// then straddle the peak and converge slowly (measured at CV² = 0.08 over 469 days: 9 nodes
/// 1.8 dB, 31 nodes still 0.7 dB off a fine reference), so the numerical gate (CALIBRATION.md
/// §5.5) fired on fitted speed spreads. An equally spaced rule resolves a peak once its spacing
/// 8σ/n is below ~ζ and converges steadily as n grows. The truncation at 4σ drops 6·10⁻⁵ of the
/// mass. As σ → 0 every node tends to the nominal speed, so the model is continuous at the null.
pub fn normal_midpoint_rule(n: usize) -> (Vec<f64>, Vec<f64>) {
    let n = n.max(1);
    let h = 8.0 / n as f64;
    let raw: Vec<f64> = (0..n).map(|i| -4.0 + h * (i as f64 + 0.5)).collect();
    let w: Vec<f64> = raw.iter().map(|z| (-0.5 * z * z).exp()).collect();
    let wsum: f64 = w.iter().sum();
    let w: Vec<f64> = w.iter().map(|x| x / wsum).collect();
    let var: f64 = raw.iter().zip(&w).map(|(z, wz)| wz * z * z).sum();
    let sd = if var > 0.0 { var.sqrt() } else { 1.0 };
    (raw.iter().map(|z| z / sd).collect(), w)
}

/// Bessel J1 by its power series (x ≤ ~12 is all the Airy filter needs; beyond, the filter is
/// taken as its asymptotic envelope).
fn bessel_j1(x: f64) -> f64 {
    if x.abs() > 12.0 {
        return (2.0 / (std::f64::consts::PI * x)).sqrt() * (x - 0.75 * std::f64::consts::PI).cos();
    }
    let mut term = x / 2.0;
    let mut sum = term;
    let q = -(x * x) / 4.0;
    for k in 1..60 {
        term *= q / (k as f64 * (k as f64 + 1.0));
        sum += term;
        if term.abs() < 1e-17 * sum.abs().max(1e-300) {
            break;
        }
    }
    sum
}

/// The surrogate: a configuration plus precomputed quadrature (plan once, solve many).
#[derive(Debug, Clone)]
pub struct Surrogate {
    pub config: SurrogateConfig,
    pub band_centres_m: Vec<f64>,
    gh_nodes: Vec<f64>,
    gh_weights: Vec<f64>,
    /// Extra out-of-library truth modifiers (zero for fitting).
    pub extras: Extras,
}

impl Surrogate {
    pub fn new(config: SurrogateConfig, band_centres_m: Vec<f64>) -> Self {
        let (gh_nodes, gh_weights) = match config.implementation {
            Implementation::Library => normal_midpoint_rule(config.numerics.speed_nodes),
            // The truth is the library's own speed distribution (normal in v, the engine's
            // traffic_speed_spread), integrated with 4× the nodes: the inverse crime is avoided
            // by finer numerics here, and by a different form for the contact filter. (Not a
            // uniform distribution: at equal variance a box flattens a resonance narrower than
            // the spread to 1/(2√3σ) of its area instead of 1/(√(2π)σ), so the normal library
            // would need ~1.9× the CV² to mimic it and the fitted CV² would pin at its bound.)
            Implementation::Alternative => {
                normal_midpoint_rule(4 * config.numerics.speed_nodes.max(3))
            }
        };
        Surrogate {
            config,
            band_centres_m,
            gh_nodes,
            gh_weights,
            extras: Extras::default(),
        }
    }

    /// Same model with other numerics (numerical gate).
    pub fn with_numerics(&self, numerics: Numerics) -> Self {
        let mut c = self.config.clone();
        c.numerics = numerics;
        let mut s = Surrogate::new(c, self.band_centres_m.clone());
        s.extras = self.extras;
        s
    }

    /// Resonant growth (relative units) of one wheelset at frequency f.
    fn resonant(&self, f: f64, e: &EffectParams, trailing: bool) -> f64 {
        let vdf = e[EffectId::VelocityDependentFriction.slot()];
        let wander = e[EffectId::ContactPointShift.slot()] / WANDER_REF_MM2;
        let pad = e[EffectId::RailPadStiffness.slot()];
        let sleeper = e[EffectId::DiscreteSupport.slot()];
        let mut g = 0.0;
        let mut add = |fm: f64, zeta: f64, weight: f64, lateral: f64| {
            let zeta = zeta / (1.0 + 2.0 * vdf * lateral) * (1.0 + wander);
            let weight = weight * (1.0 + vdf * lateral) / (1.0 + 0.5 * wander);
            let q = (f / fm - fm / f) / (2.0 * zeta);
            g += weight / (1.0 + q * q);
        };
        for m in &self.config.modes {
            let mut fm = m.freq_hz;
            let mut w = m.weight;
            if m.name == "P2" {
                fm *= (0.5 * pad).exp();
                w *= (-0.3 * pad).exp();
            }
            if trailing {
                w *= m.trailing;
            }
            add(fm, m.zeta, w, m.lateral);
        }
        if sleeper > 0.0 {
            add(
                PINNED_PINNED_HZ * (0.1 * pad).exp(),
                0.04,
                1.5 * sleeper,
                0.0,
            );
        }
        if !trailing && self.extras.longitudinal_mode_weight > 0.0 {
            add(350.0, 0.05, self.extras.longitudinal_mode_weight, 0.0);
        }
        g
    }

    /// Growth rate [dB/day] per band at nominal time (before regime, saturation, season).
    pub fn growth_rate_db_per_day(&self, base: &BaseParams, e: &EffectParams) -> Vec<f64> {
        let c = &self.config;
        let scale = c.peak_growth_db_per_day
            * (120.0 / c.radius_m)
            * (base.ln_wear + base.ln_traffic).exp();
        let mu = base.ln_friction.exp();
        let cf = e[EffectId::ContactFilter.slot()];
        let ns = e[EffectId::NonSteadyContact.slot()];
        let cv = e[EffectId::SpeedSpread.slot()].max(0.0).sqrt();
        let wt = e[EffectId::TrailingWheelset.slot()];
        let nq = c.numerics.band_points.max(1);
        let third = (2f64).ln() / 3.0;
        self.band_centres_m
            .iter()
            .map(|&lc| {
                let mut acc = 0.0;
                for q in 0..nq {
                    let u = (q as f64 + 0.5) / nq as f64 - 0.5;
                    let lambda = lc * (u * third).exp();
                    let x = 2.0 * std::f64::consts::PI * CONTACT_SEMI_AXIS_M / lambda;
                    let filt_cf = match c.implementation {
                        // exp(−y²/4 − y⁴/192), y² = φx²: the series of ln (2J1(y)/y)² (the
                        // circular patch average) to 4th order, so the library filter follows
                        // the patch average through its main lobe, where the plain Gaussian
                        // exp(−y²/4) falls too slowly (at y = 3.4 it passes 3× the patch value and
                        // a strong filter was fitted at the range bound); beyond the lobe the two
                        // still differ (truth = Bessel form, inverse crime avoided).
                        Implementation::Library => {
                            let y2 = cf * x * x;
                            (-y2 / 4.0 - y2 * y2 / 192.0).exp()
                        }
                        Implementation::Alternative => {
                            let y = x * cf.max(0.0).sqrt();
                            if y < 1e-9 {
                                1.0
                            } else {
                                (2.0 * bessel_j1(y) / y).powi(2)
                            }
                        }
                    };
                    let filt_ns = (-ns * x / 2.0).exp();
                    // Traffic speed spread (engine/effects.rs `traffic_speed_spread`: speeds
                    // normal in v with standard deviation σ_v = CV·v0), library and truth alike;
                    // truncated at 5 % of nominal (no train passes standing still: only the 4σ
                    // tail beyond CV ≈ 0.24 is cut, weight < 10⁻⁴), weights renormalised.
                    let res = if cv == 0.0 {
                        let f = c.speed_m_s / lambda * (1.0 + 0.1 * ns);
                        self.resonant(f, e, false) + wt * self.resonant(f, e, true)
                    } else {
                        let (mut res, mut wres) = (0.0, 0.0);
                        for (xn, wn) in self.gh_nodes.iter().zip(&self.gh_weights) {
                            let v = c.speed_m_s * (1.0 + cv * xn);
                            if v < 0.05 * c.speed_m_s {
                                continue;
                            }
                            let f = v / lambda * (1.0 + 0.1 * ns);
                            res +=
                                wn * (self.resonant(f, e, false) + wt * self.resonant(f, e, true));
                            wres += wn;
                        }
                        res / wres
                    };
                    // The contact filters act on the wear response to the irregularity, so on the
                    // resonant growth and the broadband wear-off alike.
                    acc += filt_cf * filt_ns * (mu * res - c.wear_off_fraction);
                }
                scale * acc / nq as f64
            })
            .collect()
    }

    /// Band levels [dB] at the given days (sorted ascending, ≥ 0): `out[k][b]`.
    pub fn levels(&self, p: &ModelParams, days: &[f64]) -> Vec<Vec<f64>> {
        let g = self.growth_rate_db_per_day(&p.base, &p.effects);
        let inv_sat = p.effects[EffectId::PlasticFlow.slot()].max(0.0);
        let ln_ratio = p.effects[EffectId::WearRegime.slot()];
        let onset = p.effects[REGIME_ONSET_SLOT];
        let frac = self.config.numerics.max_block_fraction.clamp(1e-6, 1.0);
        let season = self.extras.seasonal_amplitude;
        let nb = self.band_centres_m.len();
        let mut out = vec![vec![0.0; nb]; days.len()];
        for b in 0..nb {
            let mut a = 10f64.powf(p.l0_db[b] / 20.0);
            let mut t = 0.0;
            for (k, &day) in days.iter().enumerate() {
                // Split the interval at the regime onset so the step lands on a block edge.
                let mut stops = Vec::with_capacity(2);
                if ln_ratio != 0.0 && onset > t && onset < day {
                    stops.push(onset);
                }
                stops.push(day);
                for stop in stops {
                    let span = stop - t;
                    if span > 0.0 {
                        let ratio = if ln_ratio != 0.0 && t >= onset {
                            ln_ratio.exp()
                        } else {
                            1.0
                        };
                        let rate = g[b] / DB_PER_NEPER * ratio;
                        let rate_max = rate.abs() * (1.0 + season.abs());
                        let nblk = ((rate_max * span / frac).ceil() as usize).clamp(1, 200_000);
                        let dt = span / nblk as f64;
                        for i in 0..nblk {
                            let mut r = rate;
                            if season != 0.0 {
                                let tm = t + (i as f64 + 0.5) * dt;
                                r *= 1.0 + season * (2.0 * std::f64::consts::PI * tm / 365.0).sin();
                            }
                            let cap = if r > 0.0 {
                                (1.0 - inv_sat * a).max(0.0)
                            } else {
                                1.0
                            };
                            a *= (1.0 + r * dt * cap).max(0.01);
                        }
                        t = stop;
                    }
                }
                out[k][b] = 20.0 * a.max(1e-12).log10();
            }
        }
        out
    }
}

fn scen_err(field: &str, v: f64, allowed: &str) -> CalibrationError {
    CalibrationError::Scenario {
        field: field.into(),
        message: format!("{v} is out of range"),
        allowed: allowed.into(),
    }
}

/// The surrogate configuration implied by a campaign's scenario (speed and radius; the rest
/// from the Stockholm reference). Reads `speed_km_h` and `radius_m` / `curve.radius_m` at top
/// level or under `overrides`.
pub fn surrogate_config_from_scenario(
    scenario: &Value,
) -> Result<SurrogateConfig, CalibrationError> {
    let mut c = SurrogateConfig::reference();
    let get = |path: &[&str]| -> Option<f64> {
        let mut v = scenario;
        for p in path {
            v = v.get(*p)?;
        }
        v.as_f64()
    };
    let speed = get(&["overrides", "speed_km_h"]).or_else(|| get(&["speed_km_h"]));
    if let Some(s) = speed {
        if !(5.0..=160.0).contains(&s) {
            return Err(scen_err("scenario.speed_km_h", s, "5..=160 km/h"));
        }
        c.speed_m_s = s / 3.6;
    }
    let radius = get(&["overrides", "curve", "radius_m"])
        .or_else(|| get(&["overrides", "radius_m"]))
        .or_else(|| get(&["radius_m"]))
        .or_else(|| get(&["curve", "radius_m"]));
    if let Some(r) = radius {
        if !(50.0..=5000.0).contains(&r) {
            return Err(scen_err("scenario.curve.radius_m", r, "50..=5000 m"));
        }
        c.radius_m = r;
    }
    Ok(c)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bands() -> Vec<f64> {
        (0..15)
            .map(|i| 0.25 * 10f64.powf(-(i as f64) / 10.0))
            .collect()
    }

    fn params(nb: usize) -> ModelParams {
        ModelParams {
            l0_db: vec![0.0; nb],
            base: BaseParams {
                ln_wear: 0.0,
                ln_friction: 0.0,
                ln_traffic: 0.0,
            },
            effects: null_effects(),
        }
    }

    #[test]
    fn library_names_match_the_engine_effects_registry() {
        // Contract with engine/effects.rs: every surrogate effect that the engine registers
        // uses the registry's name; only lateral_wander and discrete_support are surrogate-only.
        let reg: Vec<&str> = crate::engine::effects::registry()
            .iter()
            .map(|e| e.name)
            .collect();
        for e in EffectId::ALL {
            let surrogate_only =
                matches!(e, EffectId::ContactPointShift | EffectId::DiscreteSupport);
            assert_eq!(
                reg.contains(&e.name()),
                !surrogate_only,
                "{} vs registry {reg:?}",
                e.name()
            );
        }
    }

    #[test]
    fn gauss_hermite_integrates_moments() {
        // Reference: E[x²] = 1, E[x⁴] = 3 for a standard normal; 5-point rule exact to degree 9.
        let (x, w) = gauss_hermite(5);
        let m2: f64 = x.iter().zip(&w).map(|(x, w)| w * x * x).sum();
        let m4: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(4)).sum();
        assert!(
            (m2 - 1.0).abs() < 1e-12 && (m4 - 3.0).abs() < 1e-10,
            "moments {m2} {m4} (tol 1e-10)"
        );
    }

    #[test]
    fn normal_midpoint_rule_has_unit_variance_and_normal_kurtosis() {
        // Reference: standard normal E[x²] = 1 (exact by construction, tol 1e-12) and E[x⁴] = 3
        // (equally spaced rule on ±4, 17 nodes: tol 0.02).
        let (x, w) = normal_midpoint_rule(17);
        let m0: f64 = w.iter().sum();
        let m2: f64 = x.iter().zip(&w).map(|(x, w)| w * x * x).sum();
        let m4: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(4)).sum();
        assert!(
            (m0 - 1.0).abs() < 1e-12 && (m2 - 1.0).abs() < 1e-12 && (m4 - 3.0).abs() < 0.02,
            "moments {m0} {m2} {m4} (tol 1e-12, 1e-12, 0.02)"
        );
    }

    /// max over bands of |ΔG| × 469 days [dB] between two speed rules at CV² = `cv2`.
    fn speed_rule_gap_db(cv2: f64, a: (Vec<f64>, Vec<f64>), b: (Vec<f64>, Vec<f64>)) -> f64 {
        let mut e = null_effects();
        e[EffectId::SpeedSpread.slot()] = cv2;
        let base = params(15).base;
        let run = |(nodes, weights): (Vec<f64>, Vec<f64>)| {
            let mut s = Surrogate::new(SurrogateConfig::reference(), bands());
            s.gh_nodes = nodes;
            s.gh_weights = weights;
            s.growth_rate_db_per_day(&base, &e)
        };
        let (ga, gb) = (run(a), run(b));
        ga.iter()
            .zip(&gb)
            .map(|(x, y)| ((x - y) * 469.0).abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn speed_average_converges_at_the_default_nodes() {
        // Reference: the same normal speed distribution on 801 nodes. Tolerance over the 469-day
        // campaign 0.15 dB (1/10 of σ = 1.5 dB, 1/5 of the numerical-gate threshold 0.5σ) for
        // the default 25 nodes up to CV² = 0.08 (measured 0.093 dB; 17 nodes: 0.51 dB), 0.02 dB
        // for the refined 49 (measured 0.009 dB).
        let fine = normal_midpoint_rule(801);
        for cv2 in [0.02, 0.05, 0.08] {
            let d25 = speed_rule_gap_db(cv2, normal_midpoint_rule(25), fine.clone());
            let d49 = speed_rule_gap_db(cv2, normal_midpoint_rule(49), fine.clone());
            assert!(
                d25 < 0.15 && d49 < 0.02,
                "CV² {cv2}: 25 nodes {d25:.3} dB (tol 0.15), 49 nodes {d49:.3} dB (tol 0.02)"
            );
        }
    }

    #[test]
    fn truth_speed_spread_is_representable_by_the_library() {
        // T1 hides the library effect itself (CALIBRATION.md §6.2): the truth's speed average
        // (Implementation::Alternative, 4× the nodes) must stay within 0.25 dB over 469 days of
        // the library's at the same CV², across the plausible range (measured 0.167 dB at the
        // bound 0.09, 0.038 dB at 0.05). Contrast (the former truth):
        // a uniform distribution of the same variance, midpoints on ±√3, differs by > 1 dB at
        // CV² = 0.05, which the normal library could only mimic with a larger CV².
        let lib = SurrogateConfig::reference();
        let mut alt = SurrogateConfig::reference();
        alt.implementation = Implementation::Alternative;
        let (sl, sa) = (Surrogate::new(lib, bands()), Surrogate::new(alt, bands()));
        let rule = |s: &Surrogate| (s.gh_nodes.clone(), s.gh_weights.clone());
        for cv2 in [0.01, 0.03, 0.05, 0.09] {
            let d = speed_rule_gap_db(cv2, rule(&sl), rule(&sa));
            assert!(d < 0.25, "CV² {cv2}: library vs truth {d:.3} dB (tol 0.25)");
        }
        let n = 68;
        let h = 2.0 * 3f64.sqrt() / n as f64;
        let uniform: Vec<f64> = (0..n)
            .map(|i| -(3f64.sqrt()) + h * (i as f64 + 0.5))
            .collect();
        let d = speed_rule_gap_db(0.05, rule(&sa), (uniform, vec![1.0 / n as f64; n]));
        assert!(
            d > 1.0,
            "uniform vs normal at CV² 0.05: {d:.3} dB (expected > 1)"
        );
    }

    #[test]
    fn growth_peaks_in_the_4_to_14_cm_band_at_30_km_h() {
        // Reference: thesis-facts.md "Measured": raised roughness over 4–14 cm, peaks near 5 and 8 cm.
        let s = Surrogate::new(SurrogateConfig::reference(), bands());
        let g = s.growth_rate_db_per_day(&params(15).base, &null_effects());
        let imax = (0..15).max_by(|&a, &b| g[a].total_cmp(&g[b])).unwrap_or(0);
        let lam = s.band_centres_m[imax];
        assert!(
            (0.04..=0.14).contains(&lam),
            "peak band {lam} m outside 4–14 cm; rates {g:?}"
        );
        assert!(g[14] < 0.0, "shortest band should wear off, got {}", g[14]);
    }

    #[test]
    fn without_saturation_levels_grow_linearly_in_db() {
        // Analytic: L = L0 + G·t for pure exponential growth; explicit Euler blocks with
        // fraction 0.002 are within 0.05 dB over 469 days.
        let mut c = SurrogateConfig::reference();
        c.numerics.max_block_fraction = 0.002;
        let s = Surrogate::new(c, bands());
        let p = params(15);
        let g = s.growth_rate_db_per_day(&p.base, &p.effects);
        let l = s.levels(&p, &[0.0, 469.0]);
        for b in 0..15 {
            assert!(
                (l[1][b] - g[b] * 469.0).abs() < 0.05,
                "band {b}: {} vs {} (tol 0.05 dB)",
                l[1][b],
                g[b] * 469.0
            );
        }
    }

    #[test]
    fn stockholm_band_rises_about_10_db_from_day_139_to_300() {
        // Reference: thesis-facts.md "Measured": the 4–14 cm band level rose 10.1 dB from day
        // 139 to day 300. Band level = energy sum of the 1/3-octave bands 125…40 mm. Tolerance
        // ±2.5 dB (the surrogate is calibrated to this figure, not fitted to it exactly).
        let s = Surrogate::new(SurrogateConfig::reference(), bands());
        let p = params(15);
        let l = s.levels(&p, &[0.0, 139.0, 300.0]);
        let band = |k: usize| {
            10.0 * (3..=8)
                .map(|b| 10f64.powf(l[k][b] / 10.0))
                .sum::<f64>()
                .log10()
        };
        let rise = band(2) - band(1);
        assert!(
            (rise - 10.1).abs() < 2.5,
            "4–14 cm band rose {rise:.2} dB (reference 10.1 ± 2.5)"
        );
    }

    #[test]
    fn saturation_caps_the_level() {
        // Logistic cap: with r_sat = 2 µm (φ = 0.5) the level never exceeds 20·lg 2 = 6.02 dB.
        let s = Surrogate::new(SurrogateConfig::reference(), bands());
        let mut p = params(15);
        p.effects[EffectId::PlasticFlow.slot()] = 0.5;
        let l = s.levels(&p, &[0.0, 300.0, 2000.0]);
        for b in 0..15 {
            assert!(
                l[2][b] < 6.03,
                "band {b} level {} above the 6.02 dB cap",
                l[2][b]
            );
        }
    }
}
