//! The reference-curve study: the quantities the thesis's findings are about, for one member
//! (the preset with a set of [U] inputs overridden), each from one guidance-style growth
//! iteration (`guidance::engine::run_one`, one wear step from the ISO 3095 limit roughness)
//! on the low rail:
//!
//! | quantity | from |
//! |---|---|
//! | `growth_40mm`, `growth_50mm`, `growth_80mm` | R 120 m, µ 0.6: the band's growth rate [dB per 1e5 passages] |
//! | `growth_4_14cm` | R 120 m, µ 0.6: growth rate of the 4–14 cm band level (energy sum, as `validate`) |
//! | `growth_4_14cm_mu03` | `stockholm-r120-mu03`: the same at µ 0.3 |
//! | `ratio_r150` | 4–14 cm rate at R 150 m over the smaller of R 100 and R 125 m (`validate`'s radius finding) |
//! | `dominant_wavelength_mm` | R 120 m, µ 0.6: the strongest growth peak (`RailIteration::dominant_wavelengths_m`) |
//!
//! A member costs five engine iterations (R 120 at µ 0.6 and 0.3, R 100, 125, 150). The
//! steady state is the curving solver without the kinematic fallback: a member whose curving
//! equilibrium does not converge fails (listed with its inputs), it is not quietly evaluated
//! at an estimate.

use serde_json::{Value, json};

use super::inputs;
use crate::engine::growth::{self, Rail};
use crate::engine::presets::{self, UncertainInput};
use crate::engine::scenario::{Scenario, merge_patch};
use crate::engine::spectrum::SpectrumPlan;
use crate::guidance::engine::{one_passage_patch, run_one};

/// Names of the study's quantities, in the order of [`Study::evaluate`]'s output.
pub const QUANTITIES: [&str; 7] = [
    "growth_40mm",
    "growth_50mm",
    "growth_80mm",
    "growth_4_14cm",
    "growth_4_14cm_mu03",
    "ratio_r150",
    "dominant_wavelength_mm",
];

/// Units of [`QUANTITIES`].
pub const UNITS: [&str; 7] = ["dB/1e5", "dB/1e5", "dB/1e5", "dB/1e5", "dB/1e5", "-", "mm"];

/// The variants one member runs: (label, preset).
const VARIANTS: [(&str, &str); 5] = [
    ("R120", "stockholm-r120"),
    ("R120 mu 0.3", "stockholm-r120-mu03"),
    ("R100", "stockholm-r100"),
    ("R125", "stockholm-r125"),
    ("R150", "stockholm-r150"),
];

/// Engine evaluations per member.
pub const EVALUATIONS_PER_MEMBER: usize = VARIANTS.len();

/// The study over the scenario inputs of `stockholm-r120`'s range table.
#[derive(Debug, Clone)]
pub struct Study {
    pub inputs: Vec<UncertainInput>,
    /// A merge patch applied last to every scenario (e.g. reduced numerics for a quick
    /// check); `{}` for the study itself.
    pub extra: Value,
}

/// What one evaluation of a variant gave on the low rail.
struct Evaluated {
    rates: Vec<f64>,
    band_rate_4_14: f64,
    dominant_m: Option<f64>,
}

impl Study {
    pub fn new(extra: Value) -> Result<Self, String> {
        let inputs = presets::scenario_inputs("stockholm-r120").ok_or("unknown preset")?;
        inputs::check_table(&inputs).map_err(|e| e.to_string())?;
        Ok(Self { inputs, extra })
    }

    /// The preset's own values of the inputs.
    pub fn nominal_values(&self) -> Vec<f64> {
        self.inputs.iter().map(|i| i.nominal).collect()
    }

    /// The scenario of `variant` with the member's `values` (fields the variant fixes keep
    /// the variant's value).
    fn scenario(&self, variant: &str, values: &[f64]) -> Result<Scenario, String> {
        let mut v = presets::resolve_preset(variant).ok_or("unknown variant preset")?;
        let fixed = presets::fixed_by_variant(variant);
        let (keep, vals): (Vec<UncertainInput>, Vec<f64>) = self
            .inputs
            .iter()
            .zip(values)
            .filter(|(i, _)| !i.scenario_path().is_some_and(|p| fixed.contains(&p)))
            .map(|(i, v)| (i.clone(), *v))
            .unzip();
        merge_patch(&mut v, &inputs::overrides(&keep, &vals));
        merge_patch(&mut v, &one_passage_patch());
        merge_patch(
            &mut v,
            &json!({ "evaluate": { "rails": ["low"] },
                     "numerics": { "steady_state": "curving_solver" } }),
        );
        merge_patch(&mut v, &self.extra);
        Scenario::from_resolved_json(&v).map_err(|e| e.to_string())
    }

    fn run(&self, variant: &str, values: &[f64]) -> Result<Evaluated, String> {
        let s = self.scenario(variant, values)?;
        let rec = run_one(&s).map_err(|e| format!("{variant}: {e}"))?;
        let rail = rec
            .rails
            .iter()
            .find(|r| r.rail == Rail::Low)
            .ok_or("low rail not evaluated")?;
        let axes = growth::output_axes(&s);
        let init = growth::initial_state(&s).map_err(|e| e.to_string())?;
        let z0 = &init
            .rails
            .iter()
            .find(|(r, _)| *r == Rail::Low)
            .ok_or("low rail not in the initial state")?
            .1;
        let l0 = SpectrumPlan::new(z0.len(), init.dx_m).band_levels_db(z0);
        let idx: Vec<usize> = (0..axes.band_centres_m.len())
            .filter(|&i| (0.04..=0.125).contains(&axes.band_centres_m[i]))
            .collect();
        let level = |l: &[f64]| {
            10.0 * idx
                .iter()
                .map(|&i| 10f64.powf(l[i] / 10.0))
                .sum::<f64>()
                .log10()
        };
        let band_rate_4_14 = (level(&rail.roughness_level_db) - level(&l0)) / rec.passages * 1e5;
        Ok(Evaluated {
            rates: rail.growth_rate_db_per_1e5_passages.clone(),
            band_rate_4_14,
            dominant_m: rail.dominant_wavelengths_m.first().copied(),
        })
    }

    /// The quantities of one member with input `values` (one per input, physical units).
    pub fn evaluate(&self, values: &[f64]) -> Result<Vec<f64>, String> {
        let [r120, mu03, r100, r125, r150] = VARIANTS.map(|(_, p)| self.run(p, values));
        let (r120, mu03) = (r120?, mu03?);
        let (r100, r125, r150) = (r100?, r125?, r150?);
        let centres = crate::engine::spectrum::third_octave_centres_m();
        let band = |c: f64| {
            centres
                .iter()
                .position(|x| (x - c).abs() < 1e-9)
                .map_or(f64::NAN, |i| r120.rates[i])
        };
        Ok(vec![
            band(0.04),
            band(0.05),
            band(0.08),
            r120.band_rate_4_14,
            mu03.band_rate_4_14,
            r150.band_rate_4_14 / r100.band_rate_4_14.min(r125.band_rate_4_14),
            r120.dominant_m.map_or(f64::NAN, |l| l * 1e3),
        ])
    }
}
