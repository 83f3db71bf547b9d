//! Issue 5, the "structure term": why the time-domain passage (online Hertz + Polach law,
//! small amplitude) and the linear frequency-domain passage give different H(1/λ) on the
//! same scenario. Each difference between the two models is taken out of the time-domain
//! passage by a diagnostic switch (`passage_td::GapSwitches`, default = the model) and the
//! transfer per DFT bin compared with `LinearPassage::transfer`. Reduced size (0.8 m
//! segment, 30-bay track, low rail, as tests/growth_time_domain.rs).

use corrugation::engine::growth::Rail;
use corrugation::engine::passage::LinearPassage;
use corrugation::engine::passage_td::{CreepLaw, GapSwitches, NonHertzian, TimeDomainPassage};
use corrugation::engine::scenario::{self, Scenario, ScenarioRequest};
use rustfft::num_complex::Complex64;
use serde_json::json;

/// The reduced time-domain scenario of tests/growth_time_domain.rs (0.8 m of rail holds
/// whole periods of 40, 50, 61.5 and 80 mm; 30 sleeper bays), 16 × 16 grid.
fn reduced() -> Scenario {
    scenario::resolve(&ScenarioRequest {
        preset: Some("stockholm-r120".into()),
        overrides: Some(json!({
            "max_wear_steps": 3,
            "track": { "bays": 30 },
            "evaluate": { "rails": ["low"] },
            "numerics": { "passage_model": "time_domain", "segment_length_m": 0.8,
                          "dx_m": 5.0e-4, "time_step_s": 2.0e-5,
                          "contact_grid_nx": 16, "contact_grid_ny": 16 },
        })),
        outputs: None,
    })
    .expect("reduced scenario resolves")
}

/// DFT bins of the 0.8 m record: 80, 61.5, 50, 40 mm.
const BINS: [usize; 4] = [10, 13, 16, 20];

fn multisine(n: usize, bins: &[usize], amplitude_m: f64) -> Vec<f64> {
    (0..n)
        .map(|i| {
            bins.iter()
                .map(|&j| {
                    let ph = 0.7 * j as f64 * j as f64;
                    amplitude_m
                        * (std::f64::consts::TAU * j as f64 * i as f64 / n as f64 + ph).cos()
                })
                .sum()
        })
        .collect()
}

fn dft_bin(z: &[f64], j: usize) -> Complex64 {
    let n = z.len() as f64;
    z.iter()
        .enumerate()
        .map(|(i, x)| Complex64::from_polar(*x, -std::f64::consts::TAU * j as f64 * i as f64 / n))
        .sum()
}

/// H per bin of one time-domain passage (online Polach law, wear from it) over a 1 µm
/// multi-sine, with the given switches.
fn td_h(s: &Scenario, gap: GapSwitches) -> Vec<Complex64> {
    let mut p = TimeDomainPassage::with_options(s, CreepLaw::Polach, NonHertzian::Off)
        .expect("passage plans");
    p.set_gap_switches(gap);
    let n = (s.spec().numerics.segment_length_m / s.spec().numerics.dx_m).round() as usize;
    let z = multisine(n, &BINS, 1e-6);
    let out = p.run(&[(Rail::Low, &z)]).expect("passage runs");
    assert!(
        out.stats.contact_loss_steps == 0 && out.stats.max_newton_iterations < 30,
        "{:?}",
        out.stats
    );
    let w = &out.rails[0].1;
    BINS.iter()
        .map(|&j| dft_bin(w, j) / dft_bin(&z, j))
        .collect()
}

fn db(a: Complex64, b: Complex64) -> f64 {
    20.0 * (a.norm() / b.norm()).log10()
}

#[test]
fn full_sliding_tangent_carries_the_gap() {
    let s = reduced();
    let lin = LinearPassage::new(&s, Rail::Low).expect("linear passage");
    for t in lin.creep_tangents().expect("tangents") {
        println!("{t:?}");
    }
    let hl: Vec<Complex64> = BINS.iter().map(|&j| lin.transfer(j as f64 / 0.8)).collect();
    let variants = [
        ("model", GapSwitches::MODEL),
        (
            "coulomb",
            GapSwitches {
                full_sliding_coulomb: true,
                ..GapSwitches::MODEL
            },
        ),
        (
            "no-long",
            GapSwitches {
                longitudinal_dynamics: false,
                ..GapSwitches::MODEL
            },
        ),
        (
            "both",
            GapSwitches {
                full_sliding_coulomb: true,
                longitudinal_dynamics: false,
            },
        ),
    ];
    for (name, gap) in variants {
        let h = td_h(&s, gap);
        for (k, &j) in BINS.iter().enumerate() {
            println!(
                "{name:8} λ {:5.1} mm f {:5.1} Hz | lin {:.3e} {:+.2} Re {:+.3e} | td {:.3e} {:+.2} Re {:+.3e} | {:+.2} dB {:+.2} rad",
                800.0 / j as f64,
                s.speed_m_s() * j as f64 / 0.8,
                hl[k].norm(),
                hl[k].arg(),
                hl[k].re,
                h[k].norm(),
                h[k].arg(),
                h[k].re,
                db(h[k], hl[k]),
                (h[k] / hl[k]).arg()
            );
        }
    }
}
