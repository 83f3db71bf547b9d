//! The scenario: what a run simulates. Wire form ([`ScenarioRequest`], serde) at the boundary,
//! validated form ([`Scenario`]) inside. The engine only ever sees a [`Scenario`].
//!
//! CONTRACT (shared with the service shell, keep stable):
//! - [`resolve`]: request (preset + JSON merge-patch overrides) -> validated [`Scenario`], or
//!   [`ScenarioError`] naming every offending field with its allowed range.
//! - [`Scenario::resolved_json`]: the fully resolved scenario (preset expanded, defaults
//!   filled, engine version) stored with a run; [`Scenario::from_resolved_json`] reads it back
//!   (resume after a crash).
//! - [`Scenario::seed`], [`Scenario::planned_iterations`].
//!
//! The growth-loop issue owns the fields of [`ScenarioSpec`]; this file starts with a minimal
//! set that the growth-loop issue extends.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

use super::effects::EffectSetting;

/// A run request as a client sends it: a named preset, overrides merged into it (RFC 7396
/// JSON merge patch), and output options.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ScenarioRequest {
    /// Name of a preset in [`super::presets`]; default `stockholm-r120`.
    #[serde(default)]
    pub preset: Option<String>,
    /// Fields to override, with the same names and nesting as the resolved scenario.
    #[serde(default)]
    pub overrides: Option<Value>,
    /// What to report (rails, profile decimation).
    #[serde(default)]
    pub outputs: Option<Value>,
}

/// One offending input field.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FieldError {
    /// Dotted path of the field in the resolved scenario, e.g. `curve.radius_m`.
    pub field: String,
    /// What is wrong, in words.
    pub message: String,
    /// The allowed range or set, e.g. `50..=5000` or `one of: low, high`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub allowed: Option<String>,
}

/// Why a scenario could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    #[error("unknown preset `{name}` (known: {known:?})")]
    UnknownPreset { name: String, known: Vec<String> },
    #[error("invalid scenario: {}", .0.iter().map(|e| format!("{}: {}", e.field, e.message)).collect::<Vec<_>>().join("; "))]
    Invalid(Vec<FieldError>),
}

/// The fully resolved scenario in wire form (every field explicit).
///
/// The four top-level numbers of version 0 (`radius_m`, `speed_km_h`, `max_wear_steps`,
/// `passages_per_day`) stay where they were so that overrides written against the first
/// contract keep working; everything added since is nested by topic. Defaults live in the
/// presets (`presets.rs`) with their sources; ranges are enforced by [`validate`].
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSpec {
    /// Engine version that resolved this scenario.
    pub engine_version: String,
    /// Preset the scenario was built from.
    pub preset: String,
    /// Seed for every random choice (initial roughness phases, ...).
    pub seed: u64,
    /// Curve radius [m], 50..=5000.
    pub radius_m: f64,
    /// Vehicle speed [km/h], 5..=160.
    pub speed_km_h: f64,
    /// Number of wear steps (iterations), 1..=2000 (a year on the time-domain loop, whose
    /// per-band step bound is tighter than the linear loop's, needs about 650).
    pub max_wear_steps: u32,
    /// Traffic: bogie passages per day, 1..=100000.
    pub passages_per_day: f64,
    /// Cant (superelevation) of the curve [mm], 0..=180.
    pub cant_mm: f64,
    pub friction: FrictionSpec,
    pub vehicle: VehicleSpec,
    pub track: TrackSpec,
    pub evaluate: EvaluateSpec,
    pub initial_roughness: RoughnessSpec,
    pub iterations: IterationSpec,
    pub numerics: NumericsSpec,
    pub wear: WearSpec,
    /// Effects by registry name (see `effects.rs`): `{ "enabled": bool, <param>: number }`.
    pub effects: BTreeMap<String, Map<String, Value>>,
    pub outputs: OutputsSpec,
}

/// Friction per rail zone (Coulomb coefficient), each 0.01..=1.0.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FrictionSpec {
    /// Low rail (tread contact).
    pub low_rail: f64,
    /// High rail, crown (tread contact).
    pub high_rail_crown: f64,
    /// High rail, gauge face (flange contact).
    pub high_rail_gauge_face: f64,
}

/// Vehicle (bogie) parameters.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct VehicleSpec {
    /// Static wheel load [N], 10e3..=150e3.
    pub wheel_load_n: f64,
    /// Nominal rolling radius [m], 0.3..=0.6.
    pub wheel_radius_m: f64,
    /// Bogie wheelbase [m], 1.5..=3.5.
    pub wheelbase_m: f64,
    /// Half the distance between the nominal contact points [m], 0.7..=0.8.
    pub contact_half_distance_m: f64,
    /// Unsprung mass per wheelset [kg], 300..=4000.
    pub unsprung_mass_kg: f64,
    /// Roll moment of inertia of the wheelset about its centre [kg m²], 50..=3000.
    pub wheelset_roll_inertia_kg_m2: f64,
    /// Bogie frame mass [kg], 300..=10000.
    pub bogie_frame_mass_kg: f64,
    pub primary: PrimarySpec,
    /// Flexible wheelset modes seen at the contact points.
    pub wheelset_modes: Vec<WheelsetModeSpec>,
    /// Traction (driving) moment per wheelset [N m], -20e3..=20e3.
    pub traction_moment_nm: f64,
    /// Wheelset dynamics of the passage: `fe_c20` (the flexible finite-element C20-like
    /// wheelset of `engine::wheelset`, its own sourced parameters, rigid-body modes on the
    /// primary suspension included) or `modal_list` (rigid body from `unsprung_mass_kg` and
    /// `wheelset_roll_inertia_kg_m2` plus `wheelset_modes`; lets single modes be removed).
    pub wheelset_model: String,
}

/// Primary suspension per axlebox.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PrimarySpec {
    /// Longitudinal stiffness [N/m], 1e3..=1e9.
    pub kx_n_m: f64,
    /// Lateral stiffness [N/m], 1e3..=1e9.
    pub ky_n_m: f64,
    /// Vertical stiffness [N/m], 1e4..=1e8.
    pub kz_n_m: f64,
    /// Vertical damping [N s/m], 0..=1e6.
    pub cz_n_s_m: f64,
}

/// One wheelset mode as it appears at the contact points (modal mass normalised so that the
/// lateral modal displacement at the low-rail contact is 1).
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WheelsetModeSpec {
    /// Name, e.g. `first_symmetric_bending`.
    pub name: String,
    /// Undamped eigenfrequency [Hz], 10..=3000.
    pub frequency_hz: f64,
    /// Modal mass for unit lateral displacement at the low-rail contact [kg], 10..=1e5.
    pub modal_mass_kg: f64,
    /// Modal damping ratio, 0.001..=0.2.
    pub damping_ratio: f64,
    /// Vertical / lateral modal displacement at the low-rail contact, -5..=5.
    pub vertical_participation: f64,
    /// Lateral modal displacement at the high-rail contact relative to the low rail,
    /// -5..=5 (symmetric bending -1, antisymmetric +1 in the track frame).
    pub high_rail_lateral_ratio: f64,
}

/// Track parameters (per rail seat where it says so).
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TrackSpec {
    /// Rail profile: `bv50` or `60e1`.
    pub rail: String,
    /// Rail inclination 1:N, N in 10..=100.
    pub rail_inclination_1_in: f64,
    /// Rail mass per length [kg/m], 30..=80.
    pub rail_mass_kg_m: f64,
    /// Vertical bending second moment of area [m⁴], 5e-6..=6e-5.
    pub rail_iy_m4: f64,
    /// Lateral bending second moment of area [m⁴], 5e-7..=1e-5.
    pub rail_iz_m4: f64,
    /// Young's modulus of the rail [Pa], 1.5e11..=2.5e11.
    pub rail_youngs_modulus_pa: f64,
    /// Sleeper spacing [m], 0.4..=1.0.
    pub sleeper_spacing_m: f64,
    /// Half-sleeper mass (per rail seat) [kg], 20..=400.
    pub half_sleeper_mass_kg: f64,
    /// Rail pad vertical stiffness [N/m], 5e6..=3e9.
    pub pad_stiffness_n_m: f64,
    /// Rail pad lateral stiffness [N/m], 1e6..=3e9.
    pub pad_lateral_stiffness_n_m: f64,
    /// Rail pad damping [N s/m], 0..=1e6.
    pub pad_damping_n_s_m: f64,
    /// Ballast stiffness per rail seat [N/m], 5e6..=1e9.
    pub ballast_stiffness_n_m: f64,
    /// Ballast damping per rail seat [N s/m], 0..=1e6.
    pub ballast_damping_n_s_m: f64,
    /// Optional vibrating ballast mass per rail seat [kg], 0..=2000. Absent or 0: the
    /// ballast spring–damper acts to ground (the default model). Above 0: the ballast
    /// spring–damper sits between the sleeper and this mass, with the subgrade below it —
    /// the three-layer support of Zhai, Wang & Lin (2004), whose ballast mass is 531.4 kg
    /// per rail seat (reference/published-tables.md §2.7 [V]; `track::TrackParams` doc).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ballast_mass_kg: Option<f64>,
    /// Subgrade stiffness per rail seat under the ballast mass [N/m], 1e6..=5e9; used only
    /// with `ballast_mass_kg` > 0. Absent: 80 MN/m (Zhai et al. 2004 subballast 77.5 MN/m,
    /// published-tables.md §2.7 [V], as in `track::TrackParams::preset`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub subgrade_stiffness_n_m: Option<f64>,
    /// Subgrade damping per rail seat [N s/m], 0..=1e6; used only with `ballast_mass_kg`
    /// > 0. Absent: 30 kN s/m (Zhai et al. 2004: 31.15 kN s/m, published-tables.md §2.7 [V]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub subgrade_damping_n_s_m: Option<f64>,
    /// Number of sleeper bays of the finite track model, 10..=200.
    pub bays: u32,
    /// Rail roll (effect `rail_roll`, `track::roll`): St Venant torsion constant [m⁴],
    /// 5e-7..=5e-6. Absent: the rail's value (`track::roll::RollSection`: BV50 1.50e-6 [C],
    /// 60E1 2.092e-6 [V]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rail_torsion_constant_m4: Option<f64>,
    /// Rail roll: shear-centre height above the foot underside [m], 0.01..=0.1. Absent: the
    /// rail's value (BV50 38.9 mm, 60E1 43.7 mm [C]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rail_shear_centre_height_m: Option<f64>,
    /// Rail roll: centroid height above the foot underside [m], 0.03..=0.12. Absent: the
    /// rail's value (BV50 72.2 mm, 60E1 81.2 mm [C]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rail_centroid_height_m: Option<f64>,
    /// Rail roll: rail height = height of a crown contact above the foot underside [m],
    /// 0.1..=0.2. Absent: the rail's value (BV50 153 mm [U], 60E1 172 mm [V]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rail_height_m: Option<f64>,
    /// Rail roll: width of the rail pad under the foot [m], 0.08..=0.2 (rotational pad
    /// stiffness k_pad b²/12). Absent: the rail's foot width (BV50 134 mm [U], 60E1 150 mm
    /// [V]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pad_width_m: Option<f64>,
    /// Flexible sleeper (effect `flexible_sleepers`, `track::sleeper`): sleeper length [m],
    /// 1.5..=3.0. Absent: 2.6 m (B70-like, `SleeperBeam::b70_like` [U]). The sleeper's mass is
    /// 2 × `half_sleeper_mass_kg` (so the rigid limit is the two-layer track).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sleeper_length_m: Option<f64>,
    /// Flexible sleeper: bending stiffness EI of the equivalent uniform section [N m²],
    /// 1e5..=1e10. Absent: 5.0e6 (B70-like section at E = 38 GPa [C]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sleeper_bending_stiffness_n_m2: Option<f64>,
    /// Flexible sleeper: equivalent rectangular section depth for the Timoshenko shear and
    /// rotary inertia [m], 0 (Euler-Bernoulli) or 0.05..=0.4. Absent: 0.20 [U].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sleeper_section_depth_m: Option<f64>,
    /// Flexible sleeper: loss factor of its bending stiffness, 0..=0.3. Absent: 0.02 [U].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sleeper_loss_factor: Option<f64>,
    /// Flexible sleeper: distance from the sleeper centre to each rail seat [m], 0.3..=1.2 and
    /// below half the sleeper length. Absent: 0.7525 m (gauge 1435 mm plus a 70 mm head
    /// width, halved [C]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rail_seat_half_distance_m: Option<f64>,
}

impl TrackSpec {
    /// The flexible sleeper (`track::sleeper::SleeperBeam::b70_like` with the total mass
    /// 2 × `half_sleeper_mass_kg`) with the scenario's `sleeper_*` and
    /// `rail_seat_half_distance_m` where given.
    pub fn sleeper_beam(&self) -> super::track::sleeper::SleeperBeam {
        let mut b = super::track::sleeper::SleeperBeam::b70_like(2.0 * self.half_sleeper_mass_kg);
        if let Some(v) = self.sleeper_length_m {
            b.length_m = v;
        }
        if let Some(v) = self.sleeper_bending_stiffness_n_m2 {
            b.bending_stiffness_n_m2 = v;
        }
        if let Some(v) = self.sleeper_section_depth_m {
            b.section_depth_m = v;
        }
        if let Some(v) = self.sleeper_loss_factor {
            b.loss_factor = v;
        }
        if let Some(v) = self.rail_seat_half_distance_m {
            b.rail_seat_half_distance_m = v;
        }
        b
    }

    /// The rail's roll section: the rail's values (`track::roll::RollSection::for_rail`)
    /// with the scenario's `rail_torsion_constant_m4`, `rail_shear_centre_height_m`,
    /// `rail_centroid_height_m`, `rail_height_m`, `pad_width_m` where given.
    pub fn roll_section(&self) -> super::track::roll::RollSection {
        let mut r = super::track::roll::RollSection::for_rail(&self.rail);
        if let Some(v) = self.rail_torsion_constant_m4 {
            r.torsion_constant_m4 = v;
        }
        if let Some(v) = self.rail_shear_centre_height_m {
            r.shear_centre_height_m = v;
        }
        if let Some(v) = self.rail_centroid_height_m {
            r.centroid_height_m = v;
        }
        if let Some(v) = self.rail_height_m {
            r.rail_height_m = v;
        }
        if let Some(v) = self.pad_width_m {
            r.pad_width_m = v;
        }
        r
    }
}

/// Which wheelsets and rails are evaluated.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct EvaluateSpec {
    /// Subset of `leading`, `trailing`; at least one.
    pub wheelsets: Vec<String>,
    /// Subset of `low`, `high`; at least one.
    pub rails: Vec<String>,
}

/// Initial rail roughness.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum RoughnessSpec {
    /// Broadband roughness with the given 1/3-octave spectrum and seeded random phases.
    Spectrum {
        /// `iso3095-limit`, `cnossos-average`, or `custom` (then `levels_db` is used).
        spectrum: String,
        /// Level offset added to every band [dB], -40..=40.
        offset_db: f64,
        /// Custom levels [dB re 1 µm] in the order of the 1/3-octave band centres
        /// (250 mm ... 3.15 mm); only with `spectrum = "custom"`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        levels_db: Option<Vec<f64>>,
    },
    /// One sinusoid.
    SingleWavelength {
        /// Wavelength [m], 3.15e-3..=0.25 (snapped to the record length).
        wavelength_m: f64,
        /// Amplitude [m], 1e-9..=1e-3.
        amplitude_m: f64,
    },
    /// A measured profile, resampled (linear) to the scenario's `numerics.dx_m`, repeated if
    /// shorter than the simulated segment.
    Measured {
        /// Sample spacing [m], 1e-4..=0.05.
        dx_m: f64,
        /// Samples [m], at least 16, each |z| <= 1e-3.
        z_m: Vec<f64>,
    },
}

/// Iteration plan.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct IterationSpec {
    /// Stop once this many days of traffic are reached (with `max_wear_steps` as a cap),
    /// 0.01..=3650; `null` = run all `max_wear_steps`.
    #[serde(default)]
    pub days: Option<f64>,
    /// Largest change of the irregularity RMS allowed in one wear step, as a fraction,
    /// 0.005..=0.5.
    pub max_change_fraction: f64,
    /// Wear step of the first iteration [passages], 1..=1e7.
    pub initial_wear_step_passages: f64,
    /// Largest wear step [passages], 1..=1e8.
    pub max_wear_step_passages: f64,
}

/// Numerical settings.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct NumericsSpec {
    /// Steady state the passage is linearised about, one of [`STEADY_STATES`]:
    /// `curving_solver` (`bogie::curving::solve` with S1002 on the scenario's rail; an error
    /// with the residual where it does not converge), `curving_solver_or_estimate` (the same,
    /// falling back to the kinematic estimate with the solver's error recorded in
    /// `SteadyContact::source`), or `kinematic_estimate` (the closed-form angle-of-attack
    /// estimate documented in `passage::kinematic_steady_contacts`).
    pub steady_state: String,
    /// Passage model: `linear_frequency` (linearised passage in the wavenumber domain),
    /// `time_domain` (time stepping, post-processed non-steady contact), or
    /// `time_domain_online` (non-steady contact inside the time loop).
    pub passage_model: String,
    /// Length of the simulated rail segment [m], 0.5..=60.
    pub segment_length_m: f64,
    /// Spacing of the irregularity samples along the rail [m], 2e-4..=1.25e-3 (the shortest
    /// band, 3.15 mm, needs at least 2.5 samples per wavelength).
    pub dx_m: f64,
    /// Time step of time-domain passages [s], 1e-6..=2e-4.
    pub time_step_s: f64,
    /// Contact grid (elements along x and y) of the non-Hertzian contact, 4..=200 each.
    pub contact_grid_nx: u32,
    pub contact_grid_ny: u32,
}

/// Wear law (Archard / frictional work).
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WearSpec {
    /// Dimensionless Archard wear coefficient (mild regime), 1e-7..=1e-1.
    pub archard_k: f64,
    /// Rail hardness [Pa], 1e9..=8e9.
    pub hardness_pa: f64,
}

/// What to report.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OutputsSpec {
    /// Attach a decimated profile every N iterations (and the last), 1..=1000.
    pub profiles_every: u32,
    /// Spacing of the decimated profile [m], 1e-4..=0.05.
    pub profile_dx_m: f64,
}

/// A validated scenario. Construct with [`resolve`] or [`Scenario::from_resolved_json`].
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    spec: ScenarioSpec,
    effects: BTreeMap<&'static str, EffectSetting>,
}

impl Scenario {
    pub fn spec(&self) -> &ScenarioSpec {
        &self.spec
    }
    pub fn seed(&self) -> u64 {
        self.spec.seed
    }
    pub fn planned_iterations(&self) -> u32 {
        self.spec.max_wear_steps
    }
    /// The setting of an effect if it is switched on.
    pub fn effect(&self, name: &str) -> Option<&EffectSetting> {
        self.effects.get(name).filter(|s| s.enabled)
    }
    /// Speed [m/s].
    pub fn speed_m_s(&self) -> f64 {
        self.spec.speed_km_h / 3.6
    }
    /// The rails to evaluate, low first.
    pub fn rails(&self) -> Vec<super::growth::Rail> {
        use super::growth::Rail;
        let mut out = Vec::new();
        for (name, rail) in [("low", Rail::Low), ("high", Rail::High)] {
            if self.spec.evaluate.rails.iter().any(|r| r == name) {
                out.push(rail);
            }
        }
        out
    }
    pub fn resolved_json(&self) -> Value {
        serde_json::to_value(&self.spec).expect("scenario spec serializes")
    }
    pub fn from_resolved_json(value: &Value) -> Result<Self, ScenarioError> {
        let spec: ScenarioSpec = serde_path_to_error::deserialize(value).map_err(|e| {
            let msg = e.inner().to_string();
            ScenarioError::Invalid(vec![FieldError {
                field: Some(serde_error_path(e.path(), &msg))
                    .filter(|p| !p.is_empty())
                    .unwrap_or_else(|| "scenario".into()),
                message: msg,
                allowed: None,
            }])
        })?;
        validate(spec)
    }
}

/// Dotted path (`vehicle.wheelset_modes[0].frequency_hz`) of a deserialization error; an
/// unknown or missing field's own name is appended (serde reports the object holding it).
/// Empty for the root.
pub fn serde_error_path(path: &serde_path_to_error::Path, msg: &str) -> String {
    use serde_path_to_error::Segment;
    let mut out = String::new();
    for seg in path.iter() {
        match seg {
            Segment::Seq { index } => out.push_str(&format!("[{index}]")),
            Segment::Map { key } | Segment::Enum { variant: key } => {
                if !out.is_empty() {
                    out.push('.');
                }
                out.push_str(key);
            }
            Segment::Unknown => {}
        }
    }
    for lead in ["unknown field `", "missing field `"] {
        if let Some(name) = msg.strip_prefix(lead).and_then(|s| s.split('`').next())
            && out.rsplit(['.', '[']).next() != Some(name)
        {
            if !out.is_empty() {
                out.push('.');
            }
            out.push_str(name);
        }
    }
    out
}

/// Resolve a request into a validated scenario.
pub fn resolve(request: &ScenarioRequest) -> Result<Scenario, ScenarioError> {
    let name = request
        .preset
        .clone()
        .unwrap_or_else(|| "stockholm-r120".into());
    let mut base =
        super::presets::resolve_preset(&name).ok_or_else(|| ScenarioError::UnknownPreset {
            name: name.clone(),
            known: super::presets::list().into_iter().map(|p| p.name).collect(),
        })?;
    if let Some(patch) = &request.overrides {
        if !patch.is_object() {
            return Err(ScenarioError::Invalid(vec![FieldError {
                field: "overrides".into(),
                message: "must be a JSON object (RFC 7396 merge patch)".into(),
                allowed: Some("object".into()),
            }]));
        }
        // A tagged union replaced by another variant is replaced whole, not merged, so the
        // old variant's fields do not linger as unknown fields.
        let new_kind = patch.pointer("/initial_roughness/kind");
        if new_kind.is_some()
            && new_kind != base.pointer("/initial_roughness/kind")
            && let Some(obj) = base.as_object_mut()
        {
            obj.insert(
                "initial_roughness".into(),
                Value::Object(Default::default()),
            );
        }
        merge_patch(&mut base, patch);
    }
    if let Some(outputs) = &request.outputs {
        if !outputs.is_object() {
            return Err(ScenarioError::Invalid(vec![FieldError {
                field: "outputs".into(),
                message: "must be a JSON object".into(),
                allowed: Some("{ profiles_every, profile_dx_m, rails }".into()),
            }]));
        }
        let mut outputs = outputs.clone();
        // `outputs.rails` (DESIGN.md §7) selects the evaluated rails.
        if let Some(rails) = outputs.as_object_mut().and_then(|o| o.remove("rails")) {
            merge_patch(
                &mut base,
                &serde_json::json!({ "evaluate": { "rails": rails } }),
            );
        }
        merge_patch(&mut base, &serde_json::json!({ "outputs": outputs }));
    }
    Scenario::from_resolved_json(&base)
}

/// RFC 7396 JSON merge patch.
pub fn merge_patch(target: &mut Value, patch: &Value) {
    if let Value::Object(p) = patch {
        if !target.is_object() {
            *target = Value::Object(Default::default());
        }
        let t = target.as_object_mut().expect("object");
        for (k, v) in p {
            if v.is_null() {
                t.remove(k);
            } else {
                merge_patch(t.entry(k.clone()).or_insert(Value::Null), v);
            }
        }
    } else {
        *target = patch.clone();
    }
}

fn push(errors: &mut Vec<FieldError>, field: &str, message: String, allowed: &str) {
    errors.push(FieldError {
        field: field.into(),
        message,
        allowed: Some(allowed.into()),
    });
}

fn range(errors: &mut Vec<FieldError>, field: &str, v: f64, lo: f64, hi: f64) {
    if !(v.is_finite() && v >= lo && v <= hi) {
        errors.push(FieldError {
            field: field.into(),
            message: format!("{v} is out of range"),
            allowed: Some(format!("{lo}..={hi}")),
        });
    }
}

fn one_of(errors: &mut Vec<FieldError>, field: &str, v: &str, allowed: &[&str]) {
    if !allowed.contains(&v) {
        push(
            errors,
            field,
            format!("`{v}` is not allowed"),
            &format!("one of: {}", allowed.join(", ")),
        );
    }
}

fn subset(errors: &mut Vec<FieldError>, field: &str, v: &[String], allowed: &[&str]) {
    let bad: Vec<&String> = v
        .iter()
        .filter(|s| !allowed.contains(&s.as_str()))
        .collect();
    let mut dedup = v.to_vec();
    dedup.sort();
    dedup.dedup();
    if v.is_empty() || !bad.is_empty() || dedup.len() != v.len() {
        push(
            errors,
            field,
            format!("{v:?} must be a non-empty set without repeats"),
            &format!("subset of: {}", allowed.join(", ")),
        );
    }
}

/// Passage models this build can run: the linear frequency-domain passage
/// (`passage::LinearPassage`) and the time-domain passage (`passage_td`) with the
/// non-Hertzian non-steady contact post-processed or online.
/// The allowed values of `numerics.steady_state`.
pub const STEADY_STATES: &[&str] = &[
    "curving_solver",
    "curving_solver_or_estimate",
    "kinematic_estimate",
];

pub const PASSAGE_MODELS: &[&str] = &["linear_frequency", "time_domain", "time_domain_online"];

fn validate(spec: ScenarioSpec) -> Result<Scenario, ScenarioError> {
    let mut e = Vec::new();
    let s = &spec;
    range(&mut e, "radius_m", s.radius_m, 50.0, 5000.0);
    range(&mut e, "speed_km_h", s.speed_km_h, 5.0, 160.0);
    range(
        &mut e,
        "max_wear_steps",
        s.max_wear_steps as f64,
        1.0,
        2000.0,
    );
    range(
        &mut e,
        "passages_per_day",
        s.passages_per_day,
        1.0,
        100000.0,
    );
    range(&mut e, "cant_mm", s.cant_mm, 0.0, 180.0);

    let f = &s.friction;
    range(&mut e, "friction.low_rail", f.low_rail, 0.01, 1.0);
    range(
        &mut e,
        "friction.high_rail_crown",
        f.high_rail_crown,
        0.01,
        1.0,
    );
    range(
        &mut e,
        "friction.high_rail_gauge_face",
        f.high_rail_gauge_face,
        0.01,
        1.0,
    );

    let v = &s.vehicle;
    range(&mut e, "vehicle.wheel_load_n", v.wheel_load_n, 10e3, 150e3);
    range(&mut e, "vehicle.wheel_radius_m", v.wheel_radius_m, 0.3, 0.6);
    range(&mut e, "vehicle.wheelbase_m", v.wheelbase_m, 1.5, 3.5);
    range(
        &mut e,
        "vehicle.contact_half_distance_m",
        v.contact_half_distance_m,
        0.7,
        0.8,
    );
    range(
        &mut e,
        "vehicle.unsprung_mass_kg",
        v.unsprung_mass_kg,
        300.0,
        4000.0,
    );
    range(
        &mut e,
        "vehicle.wheelset_roll_inertia_kg_m2",
        v.wheelset_roll_inertia_kg_m2,
        50.0,
        3000.0,
    );
    range(
        &mut e,
        "vehicle.bogie_frame_mass_kg",
        v.bogie_frame_mass_kg,
        300.0,
        10000.0,
    );
    range(&mut e, "vehicle.primary.kx_n_m", v.primary.kx_n_m, 1e3, 1e9);
    range(&mut e, "vehicle.primary.ky_n_m", v.primary.ky_n_m, 1e3, 1e9);
    range(&mut e, "vehicle.primary.kz_n_m", v.primary.kz_n_m, 1e4, 1e8);
    range(
        &mut e,
        "vehicle.primary.cz_n_s_m",
        v.primary.cz_n_s_m,
        0.0,
        1e6,
    );
    range(
        &mut e,
        "vehicle.traction_moment_nm",
        v.traction_moment_nm,
        -20e3,
        20e3,
    );
    if v.wheelset_modes.len() > 20 {
        push(
            &mut e,
            "vehicle.wheelset_modes",
            format!("{} modes", v.wheelset_modes.len()),
            "0..=20 modes",
        );
    }
    for (i, m) in v.wheelset_modes.iter().enumerate() {
        let pfx = format!("vehicle.wheelset_modes[{i}]");
        range(
            &mut e,
            &format!("{pfx}.frequency_hz"),
            m.frequency_hz,
            10.0,
            3000.0,
        );
        range(
            &mut e,
            &format!("{pfx}.modal_mass_kg"),
            m.modal_mass_kg,
            10.0,
            1e5,
        );
        range(
            &mut e,
            &format!("{pfx}.damping_ratio"),
            m.damping_ratio,
            0.001,
            0.2,
        );
        range(
            &mut e,
            &format!("{pfx}.vertical_participation"),
            m.vertical_participation,
            -5.0,
            5.0,
        );
        range(
            &mut e,
            &format!("{pfx}.high_rail_lateral_ratio"),
            m.high_rail_lateral_ratio,
            -5.0,
            5.0,
        );
    }

    let t = &s.track;
    one_of(&mut e, "track.rail", &t.rail, &["bv50", "60e1"]);
    range(
        &mut e,
        "track.rail_inclination_1_in",
        t.rail_inclination_1_in,
        10.0,
        100.0,
    );
    range(&mut e, "track.rail_mass_kg_m", t.rail_mass_kg_m, 30.0, 80.0);
    range(&mut e, "track.rail_iy_m4", t.rail_iy_m4, 5e-6, 6e-5);
    range(&mut e, "track.rail_iz_m4", t.rail_iz_m4, 5e-7, 1e-5);
    range(
        &mut e,
        "track.rail_youngs_modulus_pa",
        t.rail_youngs_modulus_pa,
        1.5e11,
        2.5e11,
    );
    range(
        &mut e,
        "track.sleeper_spacing_m",
        t.sleeper_spacing_m,
        0.4,
        1.0,
    );
    range(
        &mut e,
        "track.half_sleeper_mass_kg",
        t.half_sleeper_mass_kg,
        20.0,
        400.0,
    );
    range(
        &mut e,
        "track.pad_stiffness_n_m",
        t.pad_stiffness_n_m,
        5e6,
        3e9,
    );
    range(
        &mut e,
        "track.pad_lateral_stiffness_n_m",
        t.pad_lateral_stiffness_n_m,
        1e6,
        3e9,
    );
    range(
        &mut e,
        "track.pad_damping_n_s_m",
        t.pad_damping_n_s_m,
        0.0,
        1e6,
    );
    range(
        &mut e,
        "track.ballast_stiffness_n_m",
        t.ballast_stiffness_n_m,
        5e6,
        1e9,
    );
    range(
        &mut e,
        "track.ballast_damping_n_s_m",
        t.ballast_damping_n_s_m,
        0.0,
        1e6,
    );
    if let Some(m) = t.ballast_mass_kg {
        range(&mut e, "track.ballast_mass_kg", m, 0.0, 2000.0);
    }
    if let Some(k) = t.subgrade_stiffness_n_m {
        range(&mut e, "track.subgrade_stiffness_n_m", k, 1e6, 5e9);
    }
    if let Some(c) = t.subgrade_damping_n_s_m {
        range(&mut e, "track.subgrade_damping_n_s_m", c, 0.0, 1e6);
    }
    range(&mut e, "track.bays", t.bays as f64, 10.0, 200.0);
    let roll_fields = [
        (
            "track.rail_torsion_constant_m4",
            t.rail_torsion_constant_m4,
            5e-7,
            5e-6,
        ),
        (
            "track.rail_shear_centre_height_m",
            t.rail_shear_centre_height_m,
            0.01,
            0.1,
        ),
        (
            "track.rail_centroid_height_m",
            t.rail_centroid_height_m,
            0.03,
            0.12,
        ),
        ("track.rail_height_m", t.rail_height_m, 0.1, 0.2),
        ("track.pad_width_m", t.pad_width_m, 0.08, 0.2),
    ];
    for (field, value, lo, hi) in roll_fields {
        if let Some(v) = value {
            range(&mut e, field, v, lo, hi);
        }
    }
    let sleeper_fields = [
        ("track.sleeper_length_m", t.sleeper_length_m, 1.5, 3.0),
        (
            "track.sleeper_bending_stiffness_n_m2",
            t.sleeper_bending_stiffness_n_m2,
            1e5,
            1e10,
        ),
        ("track.sleeper_loss_factor", t.sleeper_loss_factor, 0.0, 0.3),
        (
            "track.rail_seat_half_distance_m",
            t.rail_seat_half_distance_m,
            0.3,
            1.2,
        ),
    ];
    for (field, value, lo, hi) in sleeper_fields {
        if let Some(v) = value {
            range(&mut e, field, v, lo, hi);
        }
    }
    if let Some(h) = t.sleeper_section_depth_m
        && h != 0.0
    {
        range(&mut e, "track.sleeper_section_depth_m", h, 0.05, 0.4);
    }
    let sleeper = t.sleeper_beam();
    if sleeper.rail_seat_half_distance_m >= 0.5 * sleeper.length_m - 0.05 {
        e.push(FieldError {
            field: "track.rail_seat_half_distance_m".into(),
            message: format!(
                "rail seat at {} m must lie inside the sleeper (half length {} m, less 0.05 m)",
                sleeper.rail_seat_half_distance_m,
                0.5 * sleeper.length_m
            ),
            allowed: Some("< track.sleeper_length_m / 2 - 0.05".into()),
        });
    }
    let roll = t.roll_section();
    if roll.shear_centre_height_m >= roll.rail_height_m {
        e.push(FieldError {
            field: "track.rail_shear_centre_height_m".into(),
            message: format!(
                "shear centre {} m must lie below the rail top (rail_height_m {} m)",
                roll.shear_centre_height_m, roll.rail_height_m
            ),
            allowed: Some("< track.rail_height_m".into()),
        });
    }

    subset(
        &mut e,
        "evaluate.wheelsets",
        &s.evaluate.wheelsets,
        &["leading", "trailing"],
    );
    subset(
        &mut e,
        "evaluate.rails",
        &s.evaluate.rails,
        &["low", "high"],
    );

    match &s.initial_roughness {
        RoughnessSpec::Spectrum {
            spectrum,
            offset_db,
            levels_db,
        } => {
            one_of(
                &mut e,
                "initial_roughness.spectrum",
                spectrum,
                &["iso3095-limit", "cnossos-average", "custom"],
            );
            range(
                &mut e,
                "initial_roughness.offset_db",
                *offset_db,
                -40.0,
                40.0,
            );
            let n = super::spectrum::third_octave_centres_m().len();
            match (spectrum.as_str(), levels_db) {
                ("custom", Some(l)) => {
                    if l.len() != n {
                        push(
                            &mut e,
                            "initial_roughness.levels_db",
                            format!("{} levels given", l.len()),
                            &format!("exactly {n} levels (250 mm ... 3.15 mm)"),
                        );
                    }
                    for (i, x) in l.iter().enumerate() {
                        range(
                            &mut e,
                            &format!("initial_roughness.levels_db[{i}]"),
                            *x,
                            -60.0,
                            60.0,
                        );
                    }
                }
                ("custom", None) => push(
                    &mut e,
                    "initial_roughness.levels_db",
                    "required with spectrum = custom".into(),
                    &format!("{n} levels in dB re 1 µm"),
                ),
                (_, Some(_)) => push(
                    &mut e,
                    "initial_roughness.levels_db",
                    "only allowed with spectrum = custom".into(),
                    "absent",
                ),
                _ => {}
            }
        }
        RoughnessSpec::SingleWavelength {
            wavelength_m,
            amplitude_m,
        } => {
            range(
                &mut e,
                "initial_roughness.wavelength_m",
                *wavelength_m,
                3.15e-3,
                0.25,
            );
            range(
                &mut e,
                "initial_roughness.amplitude_m",
                *amplitude_m,
                1e-9,
                1e-3,
            );
        }
        RoughnessSpec::Measured { dx_m, z_m } => {
            range(&mut e, "initial_roughness.dx_m", *dx_m, 1e-4, 0.05);
            if z_m.len() < 16 || z_m.len() > 10_000_000 {
                push(
                    &mut e,
                    "initial_roughness.z_m",
                    format!("{} samples", z_m.len()),
                    "16..=10000000 samples",
                );
            }
            if let Some(i) = z_m.iter().position(|z| !(z.is_finite() && z.abs() <= 1e-3)) {
                push(
                    &mut e,
                    &format!("initial_roughness.z_m[{i}]"),
                    format!("{} is not a finite depth within ±1 mm", z_m[i]),
                    "-1e-3..=1e-3",
                );
            }
        }
    }

    let it = &s.iterations;
    if let Some(d) = it.days {
        range(&mut e, "iterations.days", d, 0.01, 3650.0);
    }
    range(
        &mut e,
        "iterations.max_change_fraction",
        it.max_change_fraction,
        0.005,
        0.5,
    );
    range(
        &mut e,
        "iterations.initial_wear_step_passages",
        it.initial_wear_step_passages,
        1.0,
        1e7,
    );
    range(
        &mut e,
        "iterations.max_wear_step_passages",
        it.max_wear_step_passages,
        1.0,
        1e8,
    );

    let n = &s.numerics;
    one_of(
        &mut e,
        "numerics.steady_state",
        &n.steady_state,
        STEADY_STATES,
    );
    one_of(
        &mut e,
        "numerics.passage_model",
        &n.passage_model,
        &["linear_frequency", "time_domain", "time_domain_online"],
    );
    if !PASSAGE_MODELS.contains(&n.passage_model.as_str())
        && ["time_domain", "time_domain_online"].contains(&n.passage_model.as_str())
    {
        push(
            &mut e,
            "numerics.passage_model",
            format!("`{}` is not available in this build", n.passage_model),
            &format!("one of: {}", PASSAGE_MODELS.join(", ")),
        );
    }
    range(
        &mut e,
        "numerics.segment_length_m",
        n.segment_length_m,
        0.5,
        60.0,
    );
    range(&mut e, "numerics.dx_m", n.dx_m, 2e-4, 1.25e-3);
    range(&mut e, "numerics.time_step_s", n.time_step_s, 1e-6, 2e-4);
    range(
        &mut e,
        "numerics.contact_grid_nx",
        n.contact_grid_nx as f64,
        4.0,
        200.0,
    );
    range(
        &mut e,
        "numerics.contact_grid_ny",
        n.contact_grid_ny as f64,
        4.0,
        200.0,
    );
    if n.passage_model.starts_with("time_domain") {
        validate_time_domain(&mut e, s);
    }
    if n.dx_m > 0.0 && n.segment_length_m / n.dx_m > 2e6 {
        push(
            &mut e,
            "numerics.segment_length_m",
            "more than 2e6 samples".into(),
            "segment_length_m / dx_m <= 2000000",
        );
    }

    range(&mut e, "wear.archard_k", s.wear.archard_k, 1e-7, 1e-1);
    range(&mut e, "wear.hardness_pa", s.wear.hardness_pa, 1e9, 8e9);
    range(
        &mut e,
        "outputs.profiles_every",
        s.outputs.profiles_every as f64,
        1.0,
        1000.0,
    );
    range(
        &mut e,
        "outputs.profile_dx_m",
        s.outputs.profile_dx_m,
        1e-4,
        0.05,
    );

    let effects = validate_effects(&mut e, &s.effects);
    // Exclusive friction laws (passage::FrictionModifier::check says why): refused here so a
    // submission gets a 422 naming both, not a job that fails at its first passage.
    let on = |name: &str| effects.get(name).is_some_and(|x: &EffectSetting| x.enabled);
    if on("friction_modifier") && on("slip_velocity_friction") {
        push(
            &mut e,
            "effects.friction_modifier.enabled",
            "the friction modifier's rising µ(s) and effects.slip_velocity_friction's falling \
             dry-rail µ(s) would act on the same contacts"
                .into(),
            "not together with effects.slip_velocity_friction.enabled = true",
        );
    }

    if e.is_empty() {
        Ok(Scenario { spec, effects })
    } else {
        Err(ScenarioError::Invalid(e))
    }
}

/// Checks of the time-domain passage (`passage_td`): the FE wheelset it steps, a track long
/// enough for run-in, segment, wheelbase and margins, and at least one time step per sample
/// (the passage shortens the step to an integer number per sample, never lengthens it).
fn validate_time_domain(e: &mut Vec<FieldError>, s: &ScenarioSpec) {
    let n = &s.numerics;
    if s.vehicle.wheelset_model != "fe_c20" {
        push(
            e,
            "numerics.passage_model",
            format!(
                "`{}` steps the finite-element wheelset; vehicle.wheelset_model is `{}`",
                n.passage_model, s.vehicle.wheelset_model
            ),
            "linear_frequency with modal_list, or vehicle.wheelset_model = fe_c20",
        );
    }
    let v = s.speed_km_h / 3.6;
    let t = &s.track;
    let need = super::passage_td::required_track_length_m(
        v,
        n.segment_length_m,
        s.vehicle.wheelbase_m,
        t.sleeper_spacing_m,
    );
    let have = t.bays as f64 * t.sleeper_spacing_m;
    if need.is_finite() && have.is_finite() && need > have {
        push(
            e,
            "numerics.segment_length_m",
            format!(
                "{} m needs {need:.2} m of track for the time-domain passage (run-in, \
                 wheelbase, margins); track.bays x track.sleeper_spacing_m = {have:.2} m",
                n.segment_length_m
            ),
            &format!(
                "<= {:.2} m with this track, or more track.bays",
                n.segment_length_m - (need - have)
            ),
        );
    }
}

fn validate_effects(
    e: &mut Vec<FieldError>,
    given: &BTreeMap<String, Map<String, Value>>,
) -> BTreeMap<&'static str, EffectSetting> {
    let registry = super::effects::registry();
    let names: Vec<&str> = registry.iter().map(|r| r.name).collect();
    for key in given.keys() {
        if !names.contains(&key.as_str()) {
            push(
                e,
                &format!("effects.{key}"),
                "unknown effect".into(),
                &format!("one of: {}", names.join(", ")),
            );
        }
    }
    let mut out = BTreeMap::new();
    for info in &registry {
        let Some(obj) = given.get(info.name) else {
            push(
                e,
                &format!("effects.{}", info.name),
                "missing (the resolved scenario lists every effect)".into(),
                "{ \"enabled\": bool, ... }",
            );
            continue;
        };
        let pfx = format!("effects.{}", info.name);
        let enabled = match obj.get("enabled") {
            Some(Value::Bool(b)) => *b,
            _ => {
                push(
                    e,
                    &format!("{pfx}.enabled"),
                    "must be true or false".into(),
                    "true, false",
                );
                false
            }
        };
        let allowed: Vec<&str> = std::iter::once("enabled")
            .chain(info.params.iter().map(|p| p.name))
            .collect();
        for k in obj.keys() {
            if !allowed.contains(&k.as_str()) {
                push(
                    e,
                    &format!("{pfx}.{k}"),
                    "unknown parameter".into(),
                    &format!("one of: {}", allowed.join(", ")),
                );
            }
        }
        let mut values = Vec::new();
        for p in &info.params {
            let f = format!("{pfx}.{}", p.name);
            match obj.get(p.name).and_then(Value::as_f64) {
                Some(x) => {
                    range(e, &f, x, p.min, p.max);
                    values.push((p.name, x));
                }
                None => push(
                    e,
                    &f,
                    "missing or not a number".into(),
                    &format!("{}..={}", p.min, p.max),
                ),
            }
        }
        out.insert(info.name, EffectSetting { enabled, values });
    }
    out
}
