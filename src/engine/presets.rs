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
