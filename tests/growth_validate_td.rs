//! Issue 5, `corrugation validate --passage-model time_domain`: the µ 0.3 finding ("the
//! initial roughness is worn off", thesis-facts.md, simulated) on the time-domain passage
//! against the linear frequency-domain one, on one short segment. On the full validate
//! numerics (2 m, 16 x 16) the time-domain passage confirms the linear passage's failure:
//! the 40 mm band (≈ 208 Hz) still grows at µ 0.3, the µ 0.3 / µ 0.6 ratio of its growth
//! rate is the linear one, and the saturating creep law (Polach, online) at the ISO 3095
//! amplitude gives the rate of its own small-amplitude limit — the linearisation about the
//! sliding equilibrium is not what keeps the roughness from wearing off. This file pins
//! that comparison at a reduced size (0.8 m, 30 bays, low rail) so it runs in the dev
//! profile in well under 40 s.

use corrugation::engine::growth::{self, Rail};
use corrugation::engine::passage::LinearPassage;
use corrugation::engine::passage::{CreepLaw, NonHertzian, PostOptions, TimeDomainPassage};
use corrugation::engine::scenario::{self, Scenario, ScenarioRequest};
use corrugation::engine::spectrum::SpectrumPlan;
use rustfft::num_complex::Complex64;
use serde_json::json;

/// The reduced low-rail time-domain scenario of `preset` (numerics of
/// `stockholm-r120-year-td` except the segment: 0.8 m holds whole periods of 40 and 50 mm;
/// 30 sleeper bays are enough for run-in, wheelbase and margins).
fn reduced(preset: &str) -> Scenario {
    reduced_with(preset, "time_domain", 16)
}

fn reduced_with(preset: &str, model: &str, grid: u32) -> Scenario {
    scenario::resolve(&ScenarioRequest {
        preset: Some(preset.into()),
        overrides: Some(json!({
            "track": { "bays": 30 },
            "evaluate": { "rails": ["low"] },
            "numerics": { "passage_model": model, "segment_length_m": 0.8,
                          "dx_m": 5.0e-4, "time_step_s": 2.0e-5,
                          "contact_grid_nx": grid, "contact_grid_ny": grid }
        })),
        outputs: None,
    })
    .expect("reduced scenario resolves")
}

/// Band-mean growth rate [dB per 1e5 passages] of one passage's wear `w` over `z` in the
/// 1/3-octave band of nominal centre `c_m`: −8.686e5 · Re(Σ Ŵ R̂*) / Σ |R̂|² over the
/// band's DFT bins (level change of r − N·w to first order in N; the same measure as
/// `validate --passage-model`'s comparison block). Band edges: IEC 61260-1 base ten, as
/// spectrum.rs.
fn band_rate(plan: &SpectrumPlan, z: &[f64], w_hat: &[Complex64], c_m: f64) -> f64 {
    let r = plan.forward(z);
    let e = (10.0 * (1.0 / c_m).log10()).round();
    let exact = 10f64.powf(e / 10.0);
    let (lo, hi) = (exact * 10f64.powf(-0.05), exact * 10f64.powf(0.05));
    let (mut num, mut den) = (0.0, 0.0);
    for j in 1..=z.len() / 2 {
        let k = plan.wavenumber_per_m(j);
        if k >= lo && k < hi {
            num += (w_hat[j] * r[j].conj()).re;
            den += r[j].norm_sqr();
        }
    }
    assert!(den > 0.0, "band {c_m} m holds no bin");
    -8.686e5 * num / den
}

fn wear_hat(plan: &SpectrumPlan, w: &[f64]) -> Vec<Complex64> {
    let m = w.iter().sum::<f64>() / w.len() as f64;
    plan.forward(&w.iter().map(|x| x - m).collect::<Vec<_>>())
}

/// Rates at 40 mm of one scenario: (linear, TD online law at 0.01 × the roughness, TD online
/// law, TD post-processed non-Hertzian non-steady contact).
fn rates_40mm(s: &Scenario, with_small: bool) -> [f64; 4] {
    let init = growth::initial_state(s).expect("initial state");
    let z = &init.rails[0].1;
    let n = z.len();
    let plan = SpectrumPlan::new(n, init.dx_m);
    let c = 0.04;
    // Linear: Ŵ = H R̂ per bin (H of a real record: conjugate on the negative bins).
    let lin = LinearPassage::new(s, Rail::Low).expect("linear passage");
    let r_hat = plan.forward(z);
    let w_lin: Vec<Complex64> = (0..n)
        .map(|j| {
            let jj = if j <= n / 2 { j } else { n - j };
            if jj == 0 {
                return Complex64::new(0.0, 0.0);
            }
            let h = lin.transfer(plan.wavenumber_per_m(jj));
            r_hat[j] * if j <= n / 2 { h } else { h.conj() }
        })
        .collect();
    let r_lin = band_rate(&plan, z, &w_lin, c);
    let r_small = if with_small {
        let small: Vec<f64> = z.iter().map(|x| 0.01 * x).collect();
        let mut law = TimeDomainPassage::with_creep_law(s, CreepLaw::Polach).expect("plans");
        let out = law.run(&[(Rail::Low, &small)]).expect("passage runs");
        band_rate(&plan, &small, &wear_hat(&plan, &out.rails[0].1), c)
    } else {
        f64::NAN
    };
    let mut td = TimeDomainPassage::with_options(s, CreepLaw::Polach, NonHertzian::PostProcessed)
        .expect("plans");
    let out = td.run(&[(Rail::Low, z)]).expect("passage runs");
    assert_eq!(out.stats.contact_loss_steps, 0, "{:?}", out.stats);
    let r_law = band_rate(&plan, z, &wear_hat(&plan, &out.online_rails[0].1), c);
    let r_td = band_rate(&plan, z, &wear_hat(&plan, &out.rails[0].1), c);
    [r_lin, r_small, r_law, r_td]
}

/// The µ 0.3 finding on the time-domain passage (validate --passage-model time_domain).
/// References: the linear frequency-domain passage on the same scenario and roughness
/// (passage.rs) and the small-amplitude limit of the time-domain passage itself.
/// Measured on the validate numerics (2 m, release, 13 Dec 2026), 40 mm band mean:
/// µ 0.6 linear +55.1, TD +37.1; µ 0.3 linear +24.3, TD law ×0.01 +19.1, TD law +19.1,
/// TD +17.5 dB/1e5 — ratio µ 0.3/µ 0.6 0.44 linear, 0.47 TD. Checked here, with the
/// tolerances:
/// 1. saturation: the online law (Hertz + Polach) at full ISO 3095 amplitude gives the
///    40 mm rate of its 0.01-amplitude limit within 2 dB/1e5 at µ 0.3 (all-sliding, where a
///    saturating law could differ most from its tangent);
/// 2. the time-domain passage (post-processed non-Hertzian non-steady contact) and the
///    linear passage agree on the sign of the 40 mm rate at µ 0.3 and µ 0.6;
/// 3. they agree on the friction contrast: the µ 0.3 / µ 0.6 ratio of the 40 mm rate within
///    0.2 of each other (a finding that only one model reproduced would break this).
#[test]
fn mu03_growth_at_40mm_is_not_a_linearisation_artefact() {
    let r06 = rates_40mm(&reduced("stockholm-r120"), false);
    let r03 = rates_40mm(&reduced("stockholm-r120-mu03"), true);
    println!(
        "40 mm, dB/1e5 [linear, TD law x0.01, TD law, TD]: mu 0.6 {r06:.1?}, mu 0.3 {r03:.1?}"
    );
    assert!(
        r03.iter()
            .chain(&r06[..1])
            .chain(&r06[2..])
            .all(|x| x.is_finite()),
        "rates finite: {r06:?} {r03:?}"
    );
    let sat = r03[2] - r03[1];
    assert!(
        sat.abs() < 2.0,
        "mu 0.3, 40 mm: online law at full amplitude {:.2} vs its 0.01-amplitude limit {:.2} \
         dB/1e5 (tol 2 dB/1e5)",
        r03[2],
        r03[1]
    );
    for (mu, r) in [("0.6", r06), ("0.3", r03)] {
        assert!(
            r[0].signum() == r[3].signum(),
            "mu {mu}, 40 mm: linear {:.2} and time-domain {:.2} dB/1e5 differ in sign",
            r[0],
            r[3]
        );
    }
    let (ratio_lin, ratio_td) = (r03[0] / r06[0], r03[3] / r06[3]);
    assert!(
        (ratio_lin - ratio_td).abs() < 0.2,
        "40 mm rate ratio mu 0.3 / mu 0.6: linear {ratio_lin:.3}, time domain {ratio_td:.3} \
         (tol 0.2)"
    );
}

/// Diagnostic (`--ignored --nocapture`): on `time_domain_online` the growth rates at
/// R ≥ 150 m and on the soft bogie rise well above the post-processed passage's (validate
/// comparison block: R200 40 mm band mean +44 online vs +22 post-processed dB/1e5). The
/// online feedback holds the non-Hertzian correction until the next evaluation (the patch
/// rolls k = ⌊nx/7.8⌋ elements per evaluation, ≈ a0/3); this prints the 40 and 50 mm band
/// rates of one passage, post-processed and online, at 16 x 16 (k = 2), at 24 x 24 (k = 3:
/// the same evaluation spacing, finer elements) and at 16 x 16 with k = 1 (half the
/// spacing, half the hold), for R 120 and R 200 m.
#[test]
#[ignore]
fn online_feedback_against_contact_grid() {
    for preset in ["stockholm-r120", "stockholm-r200"] {
        for (grid, k) in [(16u32, None), (24, None), (16, Some(1))] {
            for (model, mode) in [
                ("time_domain", NonHertzian::PostProcessed),
                ("time_domain_online", NonHertzian::Online),
            ] {
                let s = reduced_with(preset, model, grid);
                let init = growth::initial_state(&s).expect("initial state");
                let z = &init.rails[0].1;
                let plan = SpectrumPlan::new(z.len(), init.dx_m);
                let opts = PostOptions {
                    step_elements: k,
                    ..PostOptions::default()
                };
                let mut p = TimeDomainPassage::with_post_options(&s, CreepLaw::Polach, mode, opts)
                    .expect("plans");
                let out = p.run(&[(Rail::Low, z)]).expect("runs");
                let w = wear_hat(&plan, &out.rails[0].1);
                println!(
                    "{preset} {model} {grid}x{grid} k {k:?}: 40 mm {:+.1}, 50 mm {:+.1} dB/1e5 \
                     (contact steps {}, step {:.2} mm, max tangential residual {:.1e})",
                    band_rate(&plan, z, &w, 0.04),
                    band_rate(&plan, z, &w, 0.05),
                    out.stats.contact_steps,
                    out.stats.contact_step_m * 1e3,
                    out.stats.max_tangential_residual
                );
            }
        }
    }
}
