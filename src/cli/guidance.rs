//! `corrugation guidance --preset NAME [--radii 100:300:25] [--out DIR]` (issue 6): runs a
//! curve-radius guidance sweep locally with a progress bar and writes the table (CSV, JSON)
//! and the SVG plots; `--radius-m R` then answers a planner's question from it.
//! `--calibration-report report.json` (from `corrugation calibrate --out DIR`) runs the cases
//! with the wear coefficient that calibration fitted (the rule of `guidance::wear`), and
//! `--archard-k K` with a hand-written one; the table, plots and answer say which.

use std::{path::PathBuf, process::ExitCode, time::Instant};

use anyhow::Context;

use crate::guidance::{self, Query, SweepResult, engine};

#[derive(Debug, clap::Args)]
pub struct GuidanceArgs {
    /// Scenario preset (vehicle and track) the sweep starts from.
    #[arg(long, default_value = "stockholm-r120")]
    pub preset: String,
    /// Radii as FROM:TO:STEP in metres.
    #[arg(long, default_value = "100:300:25")]
    pub radii: String,
    /// Use one speed [km/h] at every radius instead of the thesis pairing 30–50 km/h.
    #[arg(long)]
    pub speed_km_h: Option<f64>,
    /// Directory for guidance.csv, guidance.json, growth.svg, interval.svg.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also answer for this radius [m] (interpolated from the sweep).
    #[arg(long)]
    pub radius_m: Option<f64>,
    /// A calibration report (report.json of `corrugation calibrate --out DIR`) whose fitted
    /// wear coefficient the cases use. A surrogate-only report's wear scale is anchored to
    /// the engine at the preset's own scenario and traffic (the report does not carry its
    /// campaign scenario, so unlike the API's `calibration_id` the CLI cannot check that
    /// vehicle, track, radius and speed match: use the preset the campaign was calibrated on).
    #[arg(long, conflicts_with = "archard_k")]
    pub calibration_report: Option<PathBuf>,
    /// A hand-written Archard wear coefficient for every case (1e-7..=0.1).
    #[arg(long)]
    pub archard_k: Option<f64>,
}

/// The wear source of the CLI sweep: the preset's, `--archard-k`, or `--calibration-report`.
fn wear_source(args: &GuidanceArgs) -> anyhow::Result<Option<guidance::WearSource>> {
    let Some(k0) = guidance::wear::preset_archard_k(&args.preset) else {
        return Ok(None);
    };
    if let Some(k) = args.archard_k {
        if !(k.is_finite() && (1e-7..=0.1).contains(&k)) {
            anyhow::bail!("--archard-k {k}: allowed 1e-7..=0.1");
        }
        return Ok(Some(guidance::WearSource::uncalibrated(k, k0)));
    }
    let Some(path) = &args.calibration_report else {
        return Ok(Some(guidance::WearSource::uncalibrated(k0, k0)));
    };
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("--calibration-report: reading {}", path.display()))?;
    let report: serde_json::Value = serde_json::from_str(&text)
        .with_context(|| format!("--calibration-report: {} is not JSON", path.display()))?;
    let ppd = crate::engine::presets::resolve_preset(&args.preset)
        .and_then(|v| {
            v.pointer("/passages_per_day")
                .and_then(serde_json::Value::as_f64)
        })
        .unwrap_or(3500.0);
    let mut anchor = guidance::anchor::anchor_with(
        serde_json::json!({ "preset": args.preset }),
        ppd,
        guidance::InterventionLevel::default(),
    );
    let fit = guidance::wear::wear_from_calibration(&report, &mut anchor)
        .map_err(|m| anyhow::anyhow!("--calibration-report {}: {m}", path.display()))?;
    Ok(Some(guidance::WearSource {
        source: guidance::WearOrigin::Calibration,
        archard_k: fit.archard_k,
        preset_archard_k: k0,
        k_ratio: fit.archard_k / k0,
        calibration_id: Some(path.display().to_string()),
        verdict: Some(fit.verdict),
        fit: Some(fit.fit),
        effect: fit.effect,
    }))
}

/// Parse FROM:TO:STEP into an ascending list of radii.
pub fn parse_radii(s: &str) -> anyhow::Result<Vec<f64>> {
    let parts: Vec<f64> = s
        .split(':')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .with_context(|| {
            format!("--radii `{s}`: expected FROM:TO:STEP in metres, e.g. 100:300:25")
        })?;
    let [from, to, step] = parts[..] else {
        anyhow::bail!("--radii `{s}`: expected FROM:TO:STEP in metres, e.g. 100:300:25");
    };
    if !(step > 0.0 && to >= from && (to - from) / step <= 40.0) {
        anyhow::bail!("--radii `{s}`: need STEP > 0, TO >= FROM and at most 41 radii");
    }
    let n = ((to - from) / step + 1e-9).floor() as usize;
    Ok((0..=n).map(|i| from + step * i as f64).collect())
}

fn sweep(args: &GuidanceArgs) -> anyhow::Result<(SweepResult, f64)> {
    let mut spec = engine::default_sweep(&args.preset).map_err(anyhow::Error::msg)?;
    spec.radii_m = parse_radii(&args.radii)?;
    if let Some(v) = args.speed_km_h {
        spec.speed = guidance::SpeedPlan::Given { speed_km_h: v };
    }
    spec.wear = wear_source(args)?;
    if let Some(w) = &spec.wear {
        eprintln!("{}", w.caption());
    }
    spec.validate()?;
    let preset = spec.preset.clone();
    let start = Instant::now();
    // The bar redraws one line with `\r`: only on a terminal, never into a pipe or file.
    let tty = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let mut progress = |done: usize, total: usize| {
        if !tty {
            return true;
        }
        let el = start.elapsed().as_secs_f64();
        let eta = if done > 0 {
            el / done as f64 * (total - done) as f64
        } else {
            f64::NAN
        };
        let w = 30;
        let filled = done * w / total.max(1);
        eprint!(
            "\r[{}{}] {done}/{total} cases  {el:.0} s elapsed  ETA {}",
            "#".repeat(filled),
            "-".repeat(w - filled),
            if eta.is_finite() {
                format!("{eta:.0} s")
            } else {
                "?".into()
            }
        );
        true
    };
    let result = guidance::run_sweep(
        &spec,
        &mut |c| engine::evaluate(&preset, c, None),
        &mut progress,
    )?;
    if tty {
        eprintln!();
    }
    Ok((result, start.elapsed().as_secs_f64()))
}

pub fn run(args: GuidanceArgs) -> anyhow::Result<ExitCode> {
    let (result, secs) = sweep(&args)?;
    print!("{}", result.table_csv());
    eprintln!("sweep of {} cases took {secs:.1} s", result.cases.len());
    if let Some(dir) = &args.out {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        std::fs::write(dir.join("guidance.csv"), result.table_csv())?;
        std::fs::write(
            dir.join("guidance.json"),
            serde_json::to_string_pretty(&result)?,
        )?;
        std::fs::write(dir.join("growth.svg"), guidance::plot::growth_svg(&result))?;
        std::fs::write(
            dir.join("interval.svg"),
            guidance::plot::interval_svg(&result),
        )?;
        eprintln!(
            "wrote guidance.csv, guidance.json, growth.svg, interval.svg to {}",
            dir.display()
        );
    }
    if let Some(r) = args.radius_m {
        let answer = result.answer(&Query {
            radius_m: r,
            friction: None,
        })?;
        println!("{}", serde_json::to_string_pretty(&answer)?);
    }
    Ok(ExitCode::SUCCESS)
}

/// `corrugation bench guidance`: time the full default sweep (9 radii × 2 frictions × 2
/// suspensions).
pub fn bench() -> anyhow::Result<ExitCode> {
    let args = GuidanceArgs {
        preset: "stockholm-r120".into(),
        radii: "100:300:25".into(),
        speed_km_h: None,
        out: None,
        radius_m: None,
        calibration_report: None,
        archard_k: None,
    };
    let (result, secs) = sweep(&args)?;
    println!(
        "guidance default sweep: {} cases in {secs:.2} s ({:.3} s per case)",
        result.cases.len(),
        secs / result.cases.len() as f64
    );
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::{GuidanceArgs, parse_radii, wear_source};
    use crate::guidance::WearOrigin;

    fn args() -> GuidanceArgs {
        GuidanceArgs {
            preset: "stockholm-r120".into(),
            radii: "100:150:25".into(),
            speed_km_h: None,
            out: None,
            radius_m: None,
            calibration_report: None,
            archard_k: None,
        }
    }

    #[test]
    fn the_wear_source_follows_the_options() {
        // Preset k (presets.rs: stockholm-r120 wear.archard_k = 1e-4 [U]) by default.
        let w = wear_source(&args()).unwrap().unwrap();
        assert_eq!((w.source, w.archard_k), (WearOrigin::Preset, 1e-4));
        let mut a = args();
        a.archard_k = Some(8e-6);
        let w = wear_source(&a).unwrap().unwrap();
        assert_eq!(w.source, WearOrigin::Overrides);
        assert!((w.k_ratio - 0.08).abs() < 1e-12, "k ratio {}", w.k_ratio);
        a.archard_k = Some(f64::NAN);
        assert!(
            wear_source(&a)
                .unwrap_err()
                .to_string()
                .contains("--archard-k")
        );
        let mut a = args();
        a.calibration_report = Some("/nonexistent/report.json".into());
        assert!(
            wear_source(&a)
                .unwrap_err()
                .to_string()
                .contains("--calibration-report")
        );
    }

    #[test]
    fn radii_parse_and_refuse_bad_input() {
        assert_eq!(
            parse_radii("100:150:25").unwrap(),
            vec![100.0, 125.0, 150.0]
        );
        assert!(parse_radii("100:50:25").is_err());
        assert!(parse_radii("100:300").is_err());
        assert!(parse_radii("a:b:c").is_err());
        assert!(parse_radii("100:300:0").is_err());
    }
}
