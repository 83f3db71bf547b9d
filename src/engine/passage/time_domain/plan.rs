//! Planning a time-domain passage once per run: the steady contacts of the simulated
//! wheels, the contact laws, the structure (track + FE wheelsets) and the wheels' step
//! flexibilities, the non-Hertzian plans; and the per-passage spectral helpers.

use std::sync::Arc;

use rustfft::num_complex::Complex64;

use super::dense::idx;
use super::law::{LawConst, Site, creep_force, wear_depth};
use super::nonhertz::{PostPlan, post_plan};
#[cfg(test)]
use super::options::GapSwitches;
use super::options::{CreepLaw, NonHertzian, PostOptions};
use super::outcome::{PassageWear, TimeDomainError};
use crate::engine::contact::Friction;
use crate::engine::contact::wear::{WearCoefficient, WearLaw};
use crate::engine::passage::friction::FrictionModifier;
use crate::engine::passage::state::{SteadyContact, Wheelset};
use crate::engine::passage::steady::steady_contacts_for;
use crate::engine::passage::track_setup::track_params;
use crate::engine::rail::Rail;
use crate::engine::run_length::{required_track_length_m, run_in_m, track_margin_m};
use crate::engine::scenario::Scenario;
use crate::engine::spectrum::SpectrumPlan;
use crate::engine::structure::StructureSystem;
use crate::engine::track::TrackModel;
use crate::engine::wheelset::{WheelDirection, WheelsetModel, WheelsetParams};

/// The time-domain passage, planned once per run: steady contacts, the track and wheelset
/// models, the structure, the step flexibilities of the wheels.
pub struct TimeDomainPassage {
    pub(super) sites: Vec<Site>,
    pub(super) law: LawConst,
    /// Per site: creepage relaxation factor e^{−VΔt/(f a0)} (1 would be no update; None = off).
    pub(super) lag_alpha: Vec<Option<f64>>,
    pub(super) filter: bool,
    pub(super) point_shift: bool,
    pub(super) wheel_radius_m: f64,
    pub(super) system: StructureSystem,
    /// Wheel step flexibility [site][dir][site][dir] for sites on the same wheelset.
    pub(super) s_wheel: Vec<f64>,
    pub(super) rails: Vec<Rail>,
    pub(super) n_samples: usize,
    pub(super) dx_m: f64,
    pub(super) steps_per_sample: usize,
    pub(super) run_in_steps: usize,
    pub(super) x_ref_m: f64,
    pub(super) sleeper_spacing_m: f64,
    pub(super) plan: SpectrumPlan,
    /// Post-processing of the non-Hertzian non-steady contact, one per site (None: wear from
    /// the online law).
    pub(super) post: Option<Vec<PostPlan>>,
    /// Copies of the plans for the post-processing workers 1.. (worker 0 uses `post`).
    pub(super) post_spare: Vec<Vec<PostPlan>>,
    pub(super) post_options: PostOptions,
    /// The non-Hertzian contact runs inside the time loop (`time_domain_online`).
    pub(super) online: bool,
    /// Online mode: the non-Hertzian minus the online law's forces at the last contact
    /// evaluation, added to the law until the next one (x, y, z-down on the wheel) [N].
    pub(super) correction: Vec<[f64; 3]>,
    pub(super) friction_law: Vec<Friction>,
    /// Per site: the friction modifier where it treats the site. The non-Hertzian contact
    /// then gets the modifier's rising law, evaluated on the local slip ([`contact_friction`]).
    pub(super) friction_modifier: Vec<Option<FrictionModifier>>,
    /// Chord steps in the implicit contact update (default on; see
    /// [`Self::set_jacobian_reuse`]).
    pub(super) reuse_jacobian: bool,
    /// Test-only switches of the model gap against the linear passage (default: the model).
    #[cfg(test)]
    pub(super) gap: GapSwitches,
}

impl std::fmt::Debug for TimeDomainPassage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TimeDomainPassage")
            .field("sites", &self.sites.len())
            .field("dt_s", &self.law.dt_s)
            .field("n_samples", &self.n_samples)
            .finish()
    }
}

/// The time step actually used: the largest Δt ≤ `dt_max_s` with an integer number of steps
/// per sample, V Δt = dx/m. Returns (Δt, m).
pub fn effective_time_step(speed_m_s: f64, dx_m: f64, dt_max_s: f64) -> (f64, usize) {
    let m = (dx_m / (speed_m_s * dt_max_s) - 1e-9).ceil().max(1.0) as usize;
    (dx_m / (speed_m_s * m as f64), m)
}

pub(super) fn err_s(e: impl std::fmt::Display) -> TimeDomainError {
    TimeDomainError::Structure(e.to_string())
}

pub(super) const WDIRS: [WheelDirection; 3] = [
    WheelDirection::Longitudinal,
    WheelDirection::Lateral,
    WheelDirection::Vertical,
];

impl TimeDomainPassage {
    /// Plans the passage of a scenario: Polach online; for `time_domain` the wear comes from
    /// the post-processed non-Hertzian non-steady contact.
    pub fn new(scenario: &Scenario) -> Result<Self, TimeDomainError> {
        let mode = match scenario.spec().numerics.passage_model.as_str() {
            "time_domain_online" => NonHertzian::Online,
            _ => NonHertzian::PostProcessed,
        };
        Self::with_options(scenario, CreepLaw::Polach, mode)
    }

    /// Plans the passage with a chosen online creep law, wear from the online law.
    pub fn with_creep_law(scenario: &Scenario, creep: CreepLaw) -> Result<Self, TimeDomainError> {
        Self::with_options(scenario, creep, NonHertzian::Off)
    }

    /// Plans the passage with a chosen online creep law; `post_process` evaluates the
    /// non-Hertzian non-steady contact along the rail for the simulated motion and takes the
    /// wear from it.
    pub fn with_options(
        scenario: &Scenario,
        creep: CreepLaw,
        contact: NonHertzian,
    ) -> Result<Self, TimeDomainError> {
        Self::with_post_options(scenario, creep, contact, PostOptions::default())
    }

    /// [`Self::with_options`] with chosen controls of the non-Hertzian contact evaluation.
    pub fn with_post_options(
        scenario: &Scenario,
        creep: CreepLaw,
        contact: NonHertzian,
        post_options: PostOptions,
    ) -> Result<Self, TimeDomainError> {
        post_options.validate()?;
        let s = scenario.spec();
        let num = &s.numerics;
        let v = scenario.speed_m_s();
        let n_samples = (num.segment_length_m / num.dx_m).round().max(16.0) as usize;
        let dx = num.dx_m;
        let (dt, m) = effective_time_step(v, dx, num.time_step_s);
        if s.vehicle.wheelset_model != "fe_c20" {
            return Err(TimeDomainError::Numerics {
                field: "vehicle.wheelset_model",
                what: format!(
                    "`{}`: the time-domain passage steps the finite-element wheelset",
                    s.vehicle.wheelset_model
                ),
                allowed: "fe_c20".into(),
            });
        }
        let h_step = v * dt;
        let (wheelsets, mut sites) = plan_sites(scenario, h_step)?;
        let law = law_const(scenario, v, dt, creep);
        for site in &mut sites {
            let st = &site.steady;
            let (fx, fy, _) = creep_force(
                &law,
                st,
                st.normal_force_n,
                [st.creepage_longitudinal, st.creepage_lateral],
            )
            .map_err(|what| TimeDomainError::Contact { step: 0, what })?;
            site.f0 = [fx, fy];
        }
        let lag_alpha = sites
            .iter()
            .map(|site| {
                scenario.effect("non_steady_contact").map(|e| {
                    let len = e.get("relaxation_length_factor") * site.steady.a_m;
                    (-h_step / len).exp()
                })
            })
            .collect();
        let (system, wheel_radius_m, spacing) =
            plan_structure(scenario, v, dt, n_samples as f64 * dx, wheelsets.len())?;
        let s_wheel = wheel_step_flexibility(&system, &sites)?;
        let run_in = (run_in_m(v) / dx).ceil() * dx;
        let run_in_steps = (run_in / dx).round() as usize * m;
        let x_ref_m = track_margin_m(spacing) + run_in + s.vehicle.wheelbase_m;
        let friction_law = sites
            .iter()
            .map(|site| match law.slip_friction {
                Some((a, b)) => Friction::PolachExponential {
                    mu_static: site.steady.friction,
                    a_ratio: a,
                    b_s_per_m: b,
                },
                None => Friction::Constant(site.steady.friction),
            })
            .collect();
        let friction_modifier = sites
            .iter()
            .map(|site| law.modifier.filter(|_| site.steady.friction_modified))
            .collect();
        let post = if contact != NonHertzian::Off {
            let mut plans = Vec::with_capacity(sites.len());
            for site in &sites {
                plans.push(post_plan(
                    &site.steady,
                    law.grid,
                    n_samples as f64 * dx,
                    0.5 * run_in,
                    &post_options,
                )?);
            }
            Some(plans)
        } else {
            None
        };
        // Plan copies for the post-processing workers beyond the first (clones: the kernels
        // and FFT plans are computed once).
        let post_spare = match (&post, contact) {
            (Some(plans), NonHertzian::PostProcessed) => {
                (1..post_options.threads).map(|_| plans.clone()).collect()
            }
            _ => Vec::new(),
        };
        let ns = sites.len();
        Ok(TimeDomainPassage {
            sites,
            law,
            lag_alpha,
            filter: scenario.effect("contact_filter").is_some(),
            point_shift: scenario.effect("geometric_contact_point_shift").is_some(),
            wheel_radius_m,
            system,
            s_wheel,
            rails: scenario.rails(),
            n_samples,
            dx_m: dx,
            steps_per_sample: m,
            run_in_steps,
            x_ref_m,
            sleeper_spacing_m: spacing,
            plan: SpectrumPlan::new(n_samples, dx),
            post,
            post_spare,
            post_options,
            online: contact == NonHertzian::Online,
            correction: vec![[0.0; 3]; ns],
            friction_law,
            friction_modifier,
            reuse_jacobian: true,
            #[cfg(test)]
            gap: GapSwitches::MODEL,
        })
    }

    /// Chord steps in the implicit contact update (default on): the Newton iteration of each
    /// time step reuses the last finite-difference Jacobian while it cuts the residual by
    /// [`JACOBIAN_CONTRACTION`] per step, and builds a new one otherwise and after every
    /// refresh of the rail step flexibility. Off: a new Jacobian in every iteration (plain
    /// Newton). Both converge to the same force tolerance; the wear they give is
    /// compared in tests/growth_time_domain.rs (`chord_newton_matches_full_newton`).
    pub fn set_jacobian_reuse(&mut self, on: bool) {
        self.reuse_jacobian = on;
    }

    /// Test-only switches of the gap against the linear passage ([`GapSwitches`]; default
    /// [`GapSwitches::MODEL`]).
    #[cfg(test)]
    pub fn set_gap_switches(&mut self, gap: GapSwitches) {
        self.gap = gap;
    }

    /// The wheel's longitudinal motion enters the longitudinal creepage and its force loads
    /// the wheelset (the model; [`GapSwitches::longitudinal_dynamics`] in tests).
    #[cfg(test)]
    pub(super) fn longitudinal_dynamics(&self) -> bool {
        self.gap.longitudinal_dynamics
    }
    #[cfg(not(test))]
    pub(super) fn longitudinal_dynamics(&self) -> bool {
        true
    }

    /// Coulomb's law in place of the online creep law at a fully sliding contact (never in
    /// the model; [`GapSwitches::full_sliding_coulomb`] in tests).
    #[cfg(test)]
    pub(super) fn full_sliding_coulomb(&self) -> bool {
        self.gap.full_sliding_coulomb
    }
    #[cfg(not(test))]
    pub(super) fn full_sliding_coulomb(&self) -> bool {
        false
    }

    /// The structure the passage steps (track + FE wheelsets; diagnostics of the contact
    /// receptances, `gap_tests.rs`).
    pub fn structure(&self) -> &StructureSystem {
        &self.system
    }

    /// Position of the leading contact on the track [m] when it passes the start of the
    /// measured segment (diagnostics: the measured pass covers x_ref .. x_ref + L).
    pub fn measured_start_m(&self) -> f64 {
        self.x_ref_m
    }

    /// The evaluated rails (order of the results).
    pub fn rails(&self) -> &[Rail] {
        &self.rails
    }

    /// The time step used [s].
    pub fn dt_s(&self) -> f64 {
        self.law.dt_s
    }

    /// Steady contacts of the simulated wheels.
    pub fn steady(&self) -> Vec<SteadyContact> {
        self.sites.iter().map(|s| s.steady.clone()).collect()
    }

    /// Mean wear of one passage on a smooth rail, per evaluated rail [m] (the steady wear of
    /// the online law, weighted as the passage weights it).
    pub fn steady_wear_per_passage_m(&self, rail: Rail) -> Result<f64, TimeDomainError> {
        let mut w = 0.0;
        for site in self.sites.iter().filter(|s| s.rail == rail) {
            let st = &site.steady;
            let c = [st.creepage_longitudinal, st.creepage_lateral];
            let (fx, fy, mu) = creep_force(&self.law, st, st.normal_force_n, c)
                .map_err(|what| TimeDomainError::Contact { step: 0, what })?;
            let b = st.b_m;
            w += site.weight * wear_depth(&self.law, fx.hypot(fy), c[0].hypot(c[1]), mu, b, st);
        }
        Ok(w)
    }

    /// One passage over the irregularities `z` (one per evaluated rail, `n_samples` each, in
    /// the order of [`Self::rails`]); rails not evaluated are smooth. Returns the wear of
    /// one passage per evaluated rail.
    pub fn run(&mut self, z: &[(Rail, &[f64])]) -> Result<PassageWear, TimeDomainError> {
        self.run_with(z, &mut |_| true)
    }

    /// The record filtered over a patch of semi-axis `a_m` (Gaussian σ = a/2 in the
    /// wavenumber domain, if the contact filter is on) and its slope dz/dx (spectral).
    pub(super) fn filtered(&self, z: &[f64], a_m: f64) -> (Vec<f64>, Vec<f64>) {
        let n = self.n_samples;
        let mut spec = self.plan.forward(z);
        let sigma = 0.5 * a_m;
        for (j, c) in spec.iter_mut().enumerate() {
            let jj = if j <= n / 2 {
                j as f64
            } else {
                j as f64 - n as f64
            };
            let k = std::f64::consts::TAU * jj / self.plan.length_m();
            if self.filter {
                *c *= (-0.5 * k * k * sigma * sigma).exp();
            }
        }
        let zf = self.plan.inverse_real(&spec);
        let slope = if self.point_shift {
            let d: Vec<Complex64> = spec
                .iter()
                .enumerate()
                .map(|(j, c)| {
                    if 2 * j == n {
                        return Complex64::new(0.0, 0.0);
                    }
                    let jj = if j <= n / 2 {
                        j as f64
                    } else {
                        j as f64 - n as f64
                    };
                    let k = std::f64::consts::TAU * jj / self.plan.length_m();
                    c * Complex64::new(0.0, k)
                })
                .collect();
            self.plan.inverse_real(&d)
        } else {
            vec![0.0; n]
        };
        (zf, slope)
    }

    pub(super) fn wear_law(&self) -> WearLaw {
        WearLaw {
            coefficient: WearCoefficient::Constant(self.law.archard_k),
            hardness_pa: self.law.hardness_pa,
        }
    }
}

/// The simulated contacts: the steady contacts on both rails (both wheels are in contact
/// whichever rails are evaluated) of every wheelset that has one on each rail, low rail
/// first per wheelset; the trailing wheelset one wheelbase (in steps of `h_step`) behind
/// and weighted by the effect `trailing_wheelset`.
fn plan_sites(
    scenario: &Scenario,
    h_step: f64,
) -> Result<(Vec<Wheelset>, Vec<Site>), TimeDomainError> {
    let s = scenario.spec();
    let steady = steady_contacts_for(scenario, &[Rail::Low, Rail::High])
        .map_err(|e| TimeDomainError::Steady(e.to_string()))?;
    let trailing_weight = scenario
        .effect("trailing_wheelset")
        .map(|e| e.get("weight"))
        .unwrap_or(1.0);
    let mut wheelsets: Vec<Wheelset> = Vec::new();
    for (ws, _) in &steady[0] {
        if steady[1].iter().any(|(w, _)| w == ws) && !wheelsets.contains(ws) {
            wheelsets.push(*ws);
        }
    }
    if wheelsets.is_empty() {
        return Err(TimeDomainError::Steady(
            "no wheelset has a steady contact on both rails".into(),
        ));
    }
    let wb_steps = (s.vehicle.wheelbase_m / h_step).round() as usize;
    let mut sites = Vec::new();
    for (wi, ws) in wheelsets.iter().enumerate() {
        for (ri, rail) in [Rail::Low, Rail::High].into_iter().enumerate() {
            let st = steady[ri]
                .iter()
                .find(|(w, _)| w == ws)
                .map(|(_, c)| c.clone())
                .ok_or_else(|| TimeDomainError::Steady(format!("{ws:?} on {rail:?}")))?;
            if !(st.normal_force_n > 0.0 && st.approach_m > 0.0 && st.a_m > 0.0) {
                return Err(TimeDomainError::Steady(format!(
                    "{ws:?} wheelset on the {rail:?} rail: N {} N, approach {} m",
                    st.normal_force_n, st.approach_m
                )));
            }
            let trailing = *ws == Wheelset::Trailing;
            sites.push(Site {
                ws: wi,
                rail_index: ri,
                rail,
                offset_steps: if trailing { wb_steps } else { 0 },
                c_h: st.normal_force_n / st.approach_m.powf(1.5),
                f0: [0.0; 2],
                flange: st.flange_contact,
                weight: if trailing { trailing_weight } else { 1.0 },
                steady: st,
            });
        }
    }
    Ok((wheelsets, sites))
}

/// The per-run constants of the contact laws of a scenario.
fn law_const(scenario: &Scenario, v: f64, dt: f64, creep: CreepLaw) -> LawConst {
    let s = scenario.spec();
    let num = &s.numerics;
    LawConst {
        speed_m_s: v,
        dt_s: dt,
        creep,
        grid: (num.contact_grid_nx as usize, num.contact_grid_ny as usize),
        slip_friction: scenario
            .effect("slip_velocity_friction")
            .map(|e| (e.get("ratio_at_infinite_slip"), e.get("decay_s_per_m"))),
        modifier: FrictionModifier::of(scenario),
        archard_k: s.wear.archard_k,
        hardness_pa: s.wear.hardness_pa,
        regimes: scenario
            .effect("wear_regimes")
            .map(|e| (e.get("threshold_n_per_mm2"), e.get("severe_factor"))),
    }
}

/// The structure: the scenario's track (long enough for a run over `segment_m` [m]) and
/// `n_wheelsets` FE wheelsets (rotating if `wheel_rotation`), stepped with `dt`. Returns
/// it with the wheel radius and the sleeper spacing [m].
fn plan_structure(
    scenario: &Scenario,
    v: f64,
    dt: f64,
    segment_m: f64,
    n_wheelsets: usize,
) -> Result<(StructureSystem, f64, f64), TimeDomainError> {
    let s = scenario.spec();
    let tp = track_params(scenario).map_err(err_s)?;
    let spacing = tp.sleeper_spacing_m;
    let track_len = tp.length_m();
    let seg = segment_m;
    let need = required_track_length_m(v, seg, s.vehicle.wheelbase_m, spacing);
    if need > track_len {
        return Err(TimeDomainError::Numerics {
            field: "numerics.segment_length_m",
            what: format!(
                "{seg} m needs {need:.2} m of track (run-in, wheelbase, margins), the \
                 track has {track_len:.2} m"
            ),
            allowed: "raise track.bays or shorten the segment".into(),
        });
    }
    let track = Arc::new(TrackModel::new(tp).map_err(err_s)?);
    let mut wp = WheelsetParams::c20_like();
    if let Some(e) = scenario.effect("wheel_rotation") {
        wp.rolling_speed_m_s = (v * e.get("gyroscopic_factor")).clamp(0.0, 100.0);
    }
    let wheel_radius_m = wp.wheel_radius_m;
    let wmodel = Arc::new(WheelsetModel::new(wp).map_err(err_s)?);
    let models: Vec<Arc<WheelsetModel>> = (0..n_wheelsets).map(|_| wmodel.clone()).collect();
    let system = StructureSystem::new(track, &models, dt).map_err(err_s)?;
    Ok((system, wheel_radius_m, spacing))
}

/// Wheel step flexibility [site][dir][site][dir] between the sites on the same wheelset
/// (zero across wheelsets).
fn wheel_step_flexibility(
    system: &StructureSystem,
    sites: &[Site],
) -> Result<Vec<f64>, TimeDomainError> {
    let ns = sites.len();
    let mut s_wheel = vec![0.0; 9 * ns * ns];
    for (i, a) in sites.iter().enumerate() {
        for (j, b) in sites.iter().enumerate() {
            if a.ws != b.ws {
                continue;
            }
            for (da, dira) in WDIRS.iter().enumerate() {
                for (db, dirb) in WDIRS.iter().enumerate() {
                    s_wheel[idx(ns, i, da, j, db)] = system
                        .wheel_step_flexibility(a.ws, (a.rail_index, *dira), (b.rail_index, *dirb))
                        .map_err(err_s)?;
                }
            }
        }
    }
    Ok(s_wheel)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The effective time step has an integer number of steps per sample and never exceeds
    /// the requested one (exact arithmetic, tolerance 1e-12 relative).
    #[test]
    fn effective_step_is_integer_per_sample() {
        for (v, dx, dt) in [(8.333, 5e-4, 2e-5), (20.0, 1e-3, 1e-4), (8.333, 5e-4, 6e-5)] {
            let (e, m) = effective_time_step(v, dx, dt);
            assert!(e <= dt * (1.0 + 1e-12), "{e} > {dt}");
            assert!(((v * e * m as f64) / dx - 1.0).abs() < 1e-12);
            let (_, m2) = effective_time_step(v, dx, e);
            assert_eq!(m, m2, "stable under re-application");
        }
    }
}
