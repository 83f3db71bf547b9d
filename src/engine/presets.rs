//! Named presets: fully resolved scenarios as data, each number with its source.
//!
//! Sources: `reference/presets.md` (§7 recommended preset; tags [V] read in a source,
//! [C] computed, [U] estimate) and `docs/thesis-facts.md` (the reference curve). Every [U] value is
//! an estimate chosen to reproduce the thesis' decisive figures (wheelset bending modes near 110
//! and 180 Hz, P2 near 50 Hz). Owns data only: no computation, no IO.

use serde::Serialize;
use serde_json::{Value, json};

use super::json_patch::merge_patch;

/// A preset as listed by `GET /v1/presets`.
#[derive(Debug, Clone, Serialize)]
pub struct PresetInfo {
    pub name: String,
    pub description: String,
    pub source: String,
}

/// (name, description, source, patch applied to `stockholm-r120`)
fn variants() -> Vec<(&'static str, &'static str, &'static str, Value)> {
    vec![
        (
            "stockholm-r120",
            "C20-like bogie on BV50 ballasted metro track, R = 120 m, 30 km/h, mu = 0.6, \
             ISO 3095 initial roughness",
            "Torstensson 2012 (thesis); reference/presets.md §7; thesis-facts.md",
            json!({}),
        ),
        (
            "stockholm-r120-mu03",
            "stockholm-r120 with friction 0.3 on the low rail and the high-rail crown",
            "thesis-facts.md: 'Friction 0.3: the initial roughness is worn off'",
            json!({ "friction": { "low_rail": 0.3, "high_rail_crown": 0.3 } }),
        ),
        (
            "stockholm-r120-soft",
            "stockholm-r120 with the longitudinal primary stiffness x 0.01 (academic soft bogie)",
            "thesis-facts.md, curving: 'Longitudinal primary stiffness x 0.01'",
            json!({ "vehicle": { "primary": { "kx_n_m": 1.2e5 } } }),
        ),
        (
            "stockholm-r120-year",
            "stockholm-r120 over a one-year grinding interval",
            "thesis-facts.md: grinding interval one year",
            // A coarser step bound (25 %) so a year fits in the step budget (≤ 500 steps): the
            // linear part of the update is exact per wavenumber (growth.rs), and plastic flow
            // acts in proportion to each step's passages (growth.rs `plastic_flow`), so the
            // bound paces the outputs and the splitting of wear and plastic flow; halving the
            // bound is checked by `validate` on the base preset. Plastic flow on: the linear passage keeps H fixed, so
            // without an amplitude law the growing bands grow exponentially all year; the
            // field plateau after ≈ 300 days (thesis-facts.md) is what the law represents.
            // At 10 % and 400 steps the fastest band (-Re H ≈ 8e-5 per passage, about 1200
            // passages per step) ended the run near day 130, short of the interval. With the
            // full-sliding creep tangent (passage.rs `linearise`) the 40 mm band grows a
            // little faster and 500 steps ended at day 338: 600 reach the interval.
            json!({ "iterations": { "days": 365.0, "max_change_fraction": 0.25 },
                    "max_wear_steps": 600,
                    "effects": { "plastic_flow": { "enabled": true } } }),
        ),
        (
            "stockholm-r120-year-td",
            "stockholm-r120-year with the time-domain passage (post-processed non-Hertzian \
             non-steady contact), low rail, 2 m of rail, 16 x 16 contact grid",
            "thesis-facts.md: grinding interval one year; issue 5 speed target (< 5 min)",
            // The year preset's iteration plan and plastic flow; the time-domain passage on
            // the low rail (the growing rail: the high rail shows no growth, stockholm-r120)
            // over 2 m (14 wavelengths of the longest corrugation band, 14 cm; 9 DFT bins in
            // the 5 cm band; the segment of the numerics finding) with the 16 x 16 grid,
            // whose levels are within 1 dB of a halved grid and time step (`validate`): about
            // 0.9 s of CPU per iteration, what brings the interval near the 5-minute budget
            // of issue 5 on two cores (bench passage; 2.5 m took 1.2 s). The per-band step
            // bound of the time-domain loop gives ≈ 2,400 passages per step late in the
            // year: 500 steps reached day 283, so the budget is 700 to reach day 365.
            json!({ "iterations": { "days": 365.0, "max_change_fraction": 0.25 },
                    "max_wear_steps": 700,
                    "effects": { "plastic_flow": { "enabled": true } },
                    "evaluate": { "rails": ["low"] },
                    "numerics": { "passage_model": "time_domain", "segment_length_m": 2.0,
                                  "contact_grid_nx": 16, "contact_grid_ny": 16 } }),
        ),
        (
            "stockholm-r100",
            "stockholm-r120 on R = 100 m",
            "thesis-facts.md, radius guidance (sweep 100-300 m)",
            json!({ "radius_m": 100.0 }),
        ),
        (
            "stockholm-r125",
            "stockholm-r120 on R = 125 m at 32.5 km/h",
            "thesis-facts.md: 'R = 125 m: equilibrium speed 31 km/h; 32.5 km/h studied'",
            json!({ "radius_m": 125.0, "speed_km_h": 32.5 }),
        ),
        (
            "stockholm-r150",
            "stockholm-r120 on R = 150 m",
            "thesis-facts.md, radius guidance",
            json!({ "radius_m": 150.0 }),
        ),
        (
            "stockholm-r200",
            "stockholm-r120 on R = 200 m",
            "thesis-facts.md, radius guidance",
            json!({ "radius_m": 200.0 }),
        ),
        (
            "stockholm-r300",
            "stockholm-r120 on R = 300 m",
            "thesis-facts.md, radius guidance",
            json!({ "radius_m": 300.0 }),
        ),
        (
            "ci-small",
            "stockholm-r120 on a short coarse segment with 4 wear steps, kinematic steady \
             state and modal-list wheelset: runs in milliseconds, for service tests (not for \
             physics)",
            "stockholm-r120 with reduced numerics",
            json!({
                "max_wear_steps": 4,
                "vehicle": { "wheelset_model": "modal_list" },
                "numerics": { "steady_state": "kinematic_estimate",
                              "segment_length_m": 1.024, "dx_m": 1.0e-3,
                              "contact_grid_nx": 8, "contact_grid_ny": 8 },
                "evaluate": { "rails": ["low"] },
                "outputs": { "profiles_every": 2, "profile_dx_m": 8.0e-3 }
            }),
        ),
    ]
}

pub fn list() -> Vec<PresetInfo> {
    variants()
        .into_iter()
        .map(|(name, description, source, _)| PresetInfo {
            name: name.into(),
            description: description.into(),
            source: source.into(),
        })
        .collect()
}

/// The base scenario `stockholm-r120`, every field explicit, with sources.
fn stockholm_r120() -> Value {
    json!({
        "engine_version": super::ENGINE_VERSION,
        "preset": "stockholm-r120",
        "seed": 1,
        // thesis-facts.md: reference curve R = 120 m; validation load case 30 km/h [V].
        "radius_m": 120.0,
        "speed_km_h": 30.0,
        // 40 wear steps: a few weeks of traffic at the 5 % step bound (a year: `-year`).
        "max_wear_steps": 40,
        // presets.md §5/§7: 3,500 bogie passages per track per day [C/U].
        "passages_per_day": 3500.0,
        // presets.md §7: cant 60 mm [U] (equilibrium cant at 30 km/h would be 88 mm [C]).
        "cant_mm": 60.0,
        // thesis-facts.md: 0.6 dry on the low rail and high-rail crown, 0.1 lubricated gauge face.
        "friction": { "low_rail": 0.6, "high_rail_crown": 0.6, "high_rail_gauge_face": 0.1 },
        "vehicle": {
            // presets.md §7: axle load 10 t -> 49 kN per wheel [C].
            "wheel_load_n": 49000.0,
            // presets.md §7: wheel radius 0.40 m [V].
            "wheel_radius_m": 0.40,
            // presets.md §7: wheelbase 2.2 m [U]. Steady curving is sensitive to it and to the
            // track gauge on the curve (SL's value unknown [U]; the curving solver uses the
            // nominal 1435 mm by default, the EisbBBV §12(4) curve table, 1445 mm at
            // R = 120 m, is an option: bogie::curving::CurvingCase::gauge_m). With 1.8 m
            // (outside the documented 2.0-2.5 m) and 1445 mm the leading low-rail sliding
            // limit (150-175 m) and the larger AoA at µ 0.3 come out as in the thesis
            // (tests/curving_sensitivity.rs); no source gives the wheelbase, so 2.2 m stays.
            "wheelbase_m": 2.2,
            // Standard-gauge nominal contact points at ±0.75 m.
            "contact_half_distance_m": 0.75,
            // presets.md §7: unsprung mass 1,400 kg [U], consistent with P2 ≈ 50 Hz [C].
            "unsprung_mass_kg": 1400.0,
            // Estimate [U]: two ≈ 320 kg wheels at ±0.75 m (360 kg m²) plus axle and gear.
            "wheelset_roll_inertia_kg_m2": 450.0,
            // presets.md §7: bogie frame 2,000 kg [U].
            "bogie_frame_mass_kg": 2000.0,
            // The car body's yaw restraint of the frame in steady curving (air-spring shear
            // 0.10 MN/m at ±1.0 m, support half-distance 6 m, all [U]) is taken from
            // bogie::curving::Bogie::c20_like(); the scenario does not override it.
            "primary": {
                // Estimates [U] for rubber chevron springs of a metro bogie; presets.md §1
                // gives no C20 value (none found by the issue-3 literature search either).
                // kz and cz from presets.md §7 [U].
                "kx_n_m": 1.2e7,
                "ky_n_m": 6.0e6,
                "kz_n_m": 1.0e6,
                "cz_n_s_m": 1.0e4
            },
            // presets.md §2/§7: 1st symmetric / antisymmetric bending 110 / 180 Hz, torsion
            // 80 Hz, damping 1-2 % [U]. Modal masses and participations are estimates [U]:
            // umbrella tilt of two ≈ 20 kg m² wheels seen at the tread (R = 0.4 m) gives
            // ≈ 250-300 kg for unit lateral contact displacement.
            "wheelset_modes": [
                { "name": "first_torsion", "frequency_hz": 80.0, "modal_mass_kg": 3000.0,
                  "damping_ratio": 0.015, "vertical_participation": 0.1,
                  "high_rail_lateral_ratio": -1.0 },
                { "name": "first_symmetric_bending", "frequency_hz": 110.0,
                  "modal_mass_kg": 300.0, "damping_ratio": 0.015,
                  "vertical_participation": 0.3, "high_rail_lateral_ratio": -1.0 },
                { "name": "first_antisymmetric_bending", "frequency_hz": 180.0,
                  "modal_mass_kg": 300.0, "damping_ratio": 0.015,
                  "vertical_participation": 0.3, "high_rail_lateral_ratio": 1.0 }
            ],
            // thesis-facts.md: the validation case has no driving moment; 10.5 kN m variant.
            "traction_moment_nm": 0.0,
            // The finite-element C20-like wheelset of the structures pillar (issue 4).
            "wheelset_model": "fe_c20"
        },
        "track": {
            // presets.md §3/§7: BV50, 50 kg/m, I_y 1.93e-5, I_z 3.4e-6 m⁴, E 210 GPa [U/C];
            // inclination 1:40 per the thesis.
            "rail": "bv50",
            "rail_inclination_1_in": 40.0,
            "rail_mass_kg_m": 50.0,
            "rail_iy_m4": 1.93e-5,
            "rail_iz_m4": 3.4e-6,
            "rail_youngs_modulus_pa": 2.1e11,
            // presets.md §7: 0.65 m, 130 kg, pad 120 MN/m / 30 kN s/m, ballast 50 MN/m /
            // 50 kN s/m [U]. Lateral pad stiffness: half the vertical, an estimate [U].
            "sleeper_spacing_m": 0.65,
            "half_sleeper_mass_kg": 130.0,
            "pad_stiffness_n_m": 1.2e8,
            "pad_lateral_stiffness_n_m": 6.0e7,
            "pad_damping_n_s_m": 3.0e4,
            "ballast_stiffness_n_m": 5.0e7,
            "ballast_damping_n_s_m": 5.0e4,
            // DESIGN.md §3.4: 40-60 bays.
            "bays": 60
        },
        // thesis-facts.md: the leading wheelset gives the growth; both rails are reported.
        "evaluate": { "wheelsets": ["leading"], "rails": ["low", "high"] },
        // presets.md §7 / published-tables.md §2.5: ISO 3095:2013 limit after grinding.
        "initial_roughness": { "kind": "spectrum", "spectrum": "iso3095-limit", "offset_db": 0.0 },
        "iterations": {
            "days": null,
            // Bounded change per step (DESIGN.md §3.7); 5 % keeps the explicit update within
            // 1 dB of a halved step (tested).
            "max_change_fraction": 0.05,
            "initial_wear_step_passages": 1000.0,
            "max_wear_step_passages": 50000.0
        },
        "numerics": {
            // The curving equilibrium (bogie::curving::solve_with_fallback, issue 3): at
            // R 100-150 m and mu 0.3 it gives the full sliding of the leading wheelset's
            // low-rail contact that the thesis mechanism needs (thesis-facts.md, curving),
            // which the kinematic estimate misses (adhesion + slip at R 120 m). Where it does
            // not converge (R 300 m, the soft bogie at the time of writing) the kinematic
            // estimate is used and the solver's error is recorded in `SteadyContact::source`.
            "steady_state": "curving_solver_or_estimate",
            "passage_model": "linear_frequency",
            // 10 m of rail (about 15 bays): 40 wavelengths of the longest band.
            "segment_length_m": 10.0,
            // 0.5 mm: 6 samples per wavelength at the shortest band (3.15 mm).
            "dx_m": 5.0e-4,
            // DESIGN.md §3.6: small enough for < 1 dB change up to 1 kHz when halved.
            "time_step_s": 2.0e-5,
            "contact_grid_nx": 40,
            "contact_grid_ny": 40
        },
        "wear": {
            // Mild-regime Archard coefficient of dry rail steel, order 1e-4 (Jendel 2002
            // wear map, mild region) [U]; hardness of ≈ 300 HB rail steel ≈ 3 GPa [U].
            "archard_k": 1.0e-4,
            "hardness_pa": 3.0e9
        },
        "effects": super::effects::default_settings(),
        "outputs": { "profiles_every": 5, "profile_dx_m": 2.0e-3 }
    })
}

/// The fully resolved scenario JSON of a preset, or None if unknown.
pub fn resolve_preset(name: &str) -> Option<Value> {
    let (_, _, _, patch) = variants().into_iter().find(|(n, ..)| *n == name)?;
    let mut base = stockholm_r120();
    merge_patch(&mut base, &patch);
    base["preset"] = Value::from(name);
    Some(base)
}

/// How an uncertain input is distributed over its plausible range.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Distribution {
    /// Every value in `low..=high` equally likely (a range with no preferred value).
    Uniform { low: f64, high: f64 },
    /// `ln x` uniform over `ln low..=ln high` (a stiffness or coefficient known to within a
    /// factor, not to within an amount).
    LogUniform { low: f64, high: f64 },
    /// Normal about `mean` with `sd`, truncated to `low..=high` (a value with a best estimate
    /// and a scatter about it).
    TruncatedNormal {
        mean: f64,
        sd: f64,
        low: f64,
        high: f64,
    },
}

impl Distribution {
    /// The support `(low, high)`.
    pub fn bounds(&self) -> (f64, f64) {
        match *self {
            Distribution::Uniform { low, high }
            | Distribution::LogUniform { low, high }
            | Distribution::TruncatedNormal { low, high, .. } => (low, high),
        }
    }
}

/// Where an uncertain input acts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum InputTarget {
    /// A field of the resolved scenario (dotted path): a member of an ensemble is the preset
    /// with this field overridden.
    Scenario { path: &'static str },
    /// A parameter of the curving consistency search only (`bogie::consistency::PARAMETERS`,
    /// by name): the scenario does not carry it, the passage uses `Bogie::c20_like`'s value.
    Curving { parameter: &'static str },
    /// A constant of an engine model that no scenario field reaches yet (`location` names
    /// it); listed so its range is on record, not sampled by scenario ensembles.
    EngineConstant { location: &'static str },
}

/// One [U] input of a preset: its value in the preset, its plausible range and distribution,
/// and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UncertainInput {
    pub name: &'static str,
    pub target: InputTarget,
    pub unit: &'static str,
    /// The preset's value (read from the resolved preset for a scenario input).
    pub nominal: f64,
    pub distribution: Distribution,
    /// Tag of the preset value in reference/presets.md: `U`, `C/U`, ...
    pub tag: &'static str,
    /// Why this range and distribution.
    pub reasoning: &'static str,
}

impl UncertainInput {
    /// The scenario path, if the input is a scenario field.
    pub fn scenario_path(&self) -> Option<&'static str> {
        match self.target {
            InputTarget::Scenario { path } => Some(path),
            _ => None,
        }
    }
}

/// (name, path, unit, distribution, tag, reasoning) of every scenario [U] input of the
/// reference presets; the nominal is the preset's own value.
type ScenarioRow = (
    &'static str,
    &'static str,
    &'static str,
    Distribution,
    &'static str,
    &'static str,
);

fn scenario_rows() -> Vec<ScenarioRow> {
    use Distribution::{LogUniform as Log, TruncatedNormal as Normal, Uniform as Uni};
    vec![
        (
            "cant",
            "cant_mm",
            "mm",
            Uni {
                low: 0.0,
                high: 90.0,
            },
            "U",
            "presets.md §7 sweep column: cant not found, 0 to just above the 88 mm equilibrium \
          cant of 30 km/h at R 120 m; no value preferred",
        ),
        (
            "traffic",
            "passages_per_day",
            "1/day",
            Uni {
                low: 2800.0,
                high: 4200.0,
            },
            "C/U",
            "presets.md §5: all 2-unit (2,800) to all 3-unit trains (4,200 bogie passages per \
          track per day); per-passage growth rates do not depend on it, days to a level do",
        ),
        (
            "friction_low_rail",
            "friction.low_rail",
            "-",
            Normal {
                mean: 0.6,
                sd: 0.075,
                low: 0.45,
                high: 0.75,
            },
            "U",
            "thesis: 0.6 dry; dry wheel-rail steel in service scatters about 0.45-0.75 (humidity, \
          contamination): normal about the thesis value, truncated there",
        ),
        (
            "friction_high_crown",
            "friction.high_rail_crown",
            "-",
            Normal {
                mean: 0.6,
                sd: 0.075,
                low: 0.45,
                high: 0.75,
            },
            "U",
            "as the low rail: the high-rail crown is dry (thesis)",
        ),
        (
            "friction_gauge_face",
            "friction.high_rail_gauge_face",
            "-",
            Uni {
                low: 0.05,
                high: 0.2,
            },
            "U",
            "thesis: 0.1 lubricated gauge face; a greased flange runs 0.05-0.2 depending on the \
          lubricant's film, no value preferred",
        ),
        (
            "wheel_load",
            "vehicle.wheel_load_n",
            "N",
            Uni {
                low: 41_200.0,
                high: 60_300.0,
            },
            "C",
            "presets.md §7: axle load tare 8.4 t to crush-loaded 12.3 t, half per wheel; the load \
          over a day spans the range",
        ),
        (
            "wheelbase",
            "vehicle.wheelbase_m",
            "m",
            Uni {
                low: 2.0,
                high: 2.5,
            },
            "U",
            "presets.md §1/§7: not found for the C20; typical metro 2.0-2.5 m (FLEXX Metro 3000 \
          2.5 m)",
        ),
        (
            "unsprung_mass",
            "vehicle.unsprung_mass_kg",
            "kg",
            Uni {
                low: 1200.0,
                high: 1600.0,
            },
            "U",
            "presets.md §1/§7: 1.2-1.6 t per wheelset (1.42-1.54 t on a B-type metro, §8)",
        ),
        (
            "wheelset_roll_inertia",
            "vehicle.wheelset_roll_inertia_kg_m2",
            "kg m2",
            Uni {
                low: 350.0,
                high: 800.0,
            },
            "U",
            "preset estimate 450 kg m2 (two 320 kg wheels at ±0.75 m plus axle); a B-type metro \
          wheelset has 739-801 kg m2 (presets.md §8): the range spans both",
        ),
        (
            "frame_mass",
            "vehicle.bogie_frame_mass_kg",
            "kg",
            Uni {
                low: 1500.0,
                high: 2500.0,
            },
            "U",
            "presets.md §1/§7: motor-bogie frame 1.5-2.5 t",
        ),
        (
            "primary_kx",
            "vehicle.primary.kx_n_m",
            "N/m",
            Log {
                low: 5.0e6,
                high: 2.0e7,
            },
            "U",
            "no C20 value; rubber chevron springs 5-20x stiffer longitudinally than vertically, \
          B-type metro 6.6-10.6 MN/m (presets.md §8), the consistency search's 5-20 MN/m: a \
          factor of 4, log-uniform",
        ),
        (
            "primary_ky",
            "vehicle.primary.ky_n_m",
            "N/m",
            Log {
                low: 3.0e6,
                high: 9.0e6,
            },
            "U",
            "no C20 value; B-type metro 5.2-7.8 MN/m (§8), coach file 3.75 MN/m, the consistency \
          search's 3-9 MN/m: a factor of 3, log-uniform",
        ),
        (
            "primary_kz",
            "vehicle.primary.kz_n_m",
            "N/m",
            Uni {
                low: 0.7e6,
                high: 1.5e6,
            },
            "U",
            "presets.md §7: 0.7-1.5 MN/m per axlebox (typical metro 0.8-1.5, §1)",
        ),
        (
            "primary_cz",
            "vehicle.primary.cz_n_s_m",
            "N s/m",
            Log {
                low: 5.0e3,
                high: 2.0e4,
            },
            "U",
            "preset 10 kN s/m [U], no source: a factor of 2 either way, log-uniform",
        ),
        (
            "rail_iy",
            "track.rail_iy_m4",
            "m4",
            Uni {
                low: 1.85e-5,
                high: 2.05e-5,
            },
            "C/U",
            "presets.md §3: bounded by 49E1 and 54E1 scaled by area",
        ),
        (
            "rail_iz",
            "track.rail_iz_m4",
            "m4",
            Uni {
                low: 3.0e-6,
                high: 3.7e-6,
            },
            "U",
            "presets.md §3: between 49E1 and 54E1",
        ),
        (
            "rail_inclination",
            "track.rail_inclination_1_in",
            "1:N",
            Uni {
                low: 30.0,
                high: 40.0,
            },
            "U",
            "presets.md §3: 1:40 per the thesis, Swedish main-line practice 1:30; either end or \
          between after wear of the seat",
        ),
        (
            "sleeper_spacing",
            "track.sleeper_spacing_m",
            "m",
            Uni {
                low: 0.60,
                high: 0.70,
            },
            "U",
            "presets.md §4/§7: 0.60-0.70 m (Swedish 0.65, Norwegian rules 0.60-0.75)",
        ),
        (
            "half_sleeper_mass",
            "track.half_sleeper_mass_kg",
            "kg",
            Uni {
                low: 100.0,
                high: 160.0,
            },
            "U",
            "presets.md §4/§7: 100-160 kg per rail seat (analogue sets 125-162)",
        ),
        (
            "pad_stiffness",
            "track.pad_stiffness_n_m",
            "N/m",
            Log {
                low: 8.0e7,
                high: 2.0e8,
            },
            "U",
            "presets.md §4/§7: 80-200 MN/m (analogues 65-300); a factor of 2.5, log-uniform",
        ),
        (
            "pad_lateral_stiffness",
            "track.pad_lateral_stiffness_n_m",
            "N/m",
            Log {
                low: 3.0e7,
                high: 1.2e8,
            },
            "U",
            "preset estimate half the vertical (60 MN/m); a quarter to the full vertical value \
          of the preset: log-uniform over a factor of 4",
        ),
        (
            "pad_damping",
            "track.pad_damping_n_s_m",
            "N s/m",
            Log {
                low: 1.5e4,
                high: 6.0e4,
            },
            "U",
            "preset 30 kN s/m [U]: a factor of 2 either way, log-uniform",
        ),
        (
            "ballast_stiffness",
            "track.ballast_stiffness_n_m",
            "N/m",
            Log {
                low: 4.0e7,
                high: 1.0e8,
            },
            "U",
            "presets.md §4/§7: 40-100 MN/m per rail seat; a factor of 2.5, log-uniform",
        ),
        (
            "ballast_damping",
            "track.ballast_damping_n_s_m",
            "N s/m",
            Log {
                low: 2.5e4,
                high: 1.0e5,
            },
            "U",
            "preset 50 kN s/m [U]: a factor of 2 either way, log-uniform",
        ),
        (
            "archard_k",
            "wear.archard_k",
            "-",
            Log {
                low: 1.0e-5,
                high: 1.0e-3,
            },
            "U",
            "mild-regime Archard coefficient of dry rail steel, order 1e-4 (Jendel 2002 wear \
          map) [U]: a decade either way, log-uniform (the field-calibrated value is item 6 of \
          the issue)",
        ),
        (
            "hardness",
            "wear.hardness_pa",
            "Pa",
            Uni {
                low: 2.6e9,
                high: 3.6e9,
            },
            "U",
            "rail steel of 260-360 HB (R260 to heat-treated R350HT grades)",
        ),
    ]
}

/// Curving-only inputs: the consistency search's parameters that no scenario field carries.
/// Ranges are `bogie::consistency::PARAMETERS`' (uniform, as its Latin hypercube draws them).
const CURVING_ONLY: [&str; 5] = [
    "sprung_cg_height",
    "secondary_kx",
    "bogie_centre_semi_distance",
    "track_gauge",
    "gauge_face_boundary",
];

/// Engine constants of the FE wheelset (`wheelset::WheelsetParams::c20_like`) that are [U]
/// and fixed in code: (name, location, unit, nominal, low, high, reasoning).
fn engine_constant_rows() -> Vec<UncertainInput> {
    let row = |name, location, unit, nominal, low, high, reasoning| UncertainInput {
        name,
        target: InputTarget::EngineConstant { location },
        unit,
        nominal,
        distribution: Distribution::Uniform { low, high },
        tag: "U",
        reasoning,
    };
    vec![
        row(
            "wheel_web_stiffness",
            "engine::wheelset::WheelsetParams::c20_like (wheel_web_n_m_rad)",
            "N m/rad",
            1.0e7,
            4.0e6,
            1.1e7,
            "the grid scan that calibrated the |H| peaks to 110/180 Hz (wheelset/mod.rs): \
             web 4e6-1.1e7 N m/rad; not a scenario field yet, so ensembles keep 1e7",
        ),
        row(
            "axle_body_diameter",
            "engine::wheelset::WheelsetParams::c20_like (segment y ±0.68 m)",
            "m",
            0.165,
            0.150,
            0.170,
            "presets.md §2: metro axle body 150-170 mm; not a scenario field yet",
        ),
        row(
            "wheelset_modal_damping",
            "engine::wheelset::WheelsetParams::c20_like (modal_damping_ratio)",
            "-",
            0.015,
            0.01,
            0.02,
            "presets.md §2/§7: 1-2 % (below 2 % measured on other vehicles, §8)",
        ),
    ]
}

/// The fields a variant fixes by its definition (they are what the variant studies, not
/// unknowns of it).
pub fn fixed_by_variant(name: &str) -> &'static [&'static str] {
    match name {
        "stockholm-r120-mu03" => &["friction.low_rail", "friction.high_rail_crown"],
        "stockholm-r120-soft" => &["vehicle.primary.kx_n_m"],
        _ => &[],
    }
}

/// The value at a dotted path of a resolved scenario.
pub fn value_at(resolved: &Value, path: &str) -> Option<f64> {
    let pointer = format!("/{}", path.replace('.', "/"));
    resolved.pointer(&pointer).and_then(Value::as_f64)
}

/// The table of [U] inputs of a preset: scenario inputs first (the ones an ensemble samples),
/// then the curving-only and engine-constant ones; None for an unknown preset.
pub fn uncertain_inputs(name: &str) -> Option<Vec<UncertainInput>> {
    let resolved = resolve_preset(name)?;
    let fixed = fixed_by_variant(name);
    let mut out: Vec<UncertainInput> = scenario_rows()
        .into_iter()
        .filter(|(_, path, ..)| !fixed.contains(path))
        .filter_map(|(name, path, unit, distribution, tag, reasoning)| {
            Some(UncertainInput {
                name,
                target: InputTarget::Scenario { path },
                unit,
                nominal: value_at(&resolved, path)?,
                distribution,
                tag,
                reasoning,
            })
        })
        .collect();
    let params = super::bogie::consistency::PARAMETERS;
    for p in params.iter().filter(|p| CURVING_ONLY.contains(&p.name)) {
        out.push(UncertainInput {
            name: p.name,
            target: InputTarget::Curving { parameter: p.name },
            unit: p.unit,
            nominal: p.preset,
            distribution: Distribution::Uniform {
                low: p.low,
                high: p.high,
            },
            tag: "U",
            reasoning: p.source,
        });
    }
    out.extend(engine_constant_rows());
    Some(out)
}

/// The scenario inputs of a preset's table (what a scenario ensemble samples).
pub fn scenario_inputs(name: &str) -> Option<Vec<UncertainInput>> {
    Some(
        uncertain_inputs(name)?
            .into_iter()
            .filter(|u| u.scenario_path().is_some())
            .collect(),
    )
}

/// A preset as `GET /v1/presets/{name}` and `corrugation presets show --json` give it: its
/// listing, the resolved scenario and the [U] range table; None for an unknown name.
pub fn describe(name: &str) -> Option<Value> {
    let info = list().into_iter().find(|p| p.name == name)?;
    Some(json!({
        "name": info.name,
        "description": info.description,
        "source": info.source,
        "resolved": resolve_preset(name)?,
        "uncertain_inputs": uncertain_inputs(name)?,
    }))
}
