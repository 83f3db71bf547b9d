//! `corrugation receptance`, `corrugation modes` and `corrugation bench structures`.
//! Prints tables, and a hand-written SVG plot when asked (`--svg`); all physics is in
//! `engine::{fem, track, wheelset}`.
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Instant;

use anyhow::Context as _;

use crate::engine::scenario::{self, Scenario, ScenarioError, ScenarioRequest};
use crate::engine::structure::{RailLoad, StructureSystem, WheelLoad};
use crate::engine::track::{TRACK_PRESETS, TrackDirection, TrackModel, TrackParams};
use crate::engine::wheelset::{WHEELSET_PRESETS, WheelDirection, WheelsetModel, WheelsetParams};

#[derive(Debug, clap::Args)]
pub struct ReceptanceArgs {
    /// Track: a preset (bv50-ballasted-metro, 60e1-ballasted) or a JSON file with a scenario
    /// in its wire form (`{"preset": …, "overrides": {"track": {…}}}`, as POST /v1/runs
    /// takes), whose track is built as the time-domain passage builds it.
    #[arg(long, value_name = "PRESET|FILE")]
    pub track: Option<String>,
    /// Wheelset: a preset (c20-like) or a scenario JSON file (as --track).
    #[arg(long, value_name = "PRESET|FILE")]
    pub wheelset: Option<String>,
    /// Track: hysteretic rail-pad damping, loss factor η in 0–2 (k(1 + iη) instead of the
    /// viscous pad damper; ≈ 0.25 for pads, Thompson 2024 §3). Full FE model only: it is not
    /// causal, so --reduced (the time-stepping model) refuses it.
    #[arg(long, value_name = "ETA")]
    pub pad_loss_factor: Option<f64>,
    /// Track: hysteretic ballast (and subgrade) damping, loss factor η in 0–2 (≈ 1 for
    /// ballast); as --pad-loss-factor.
    #[arg(long, value_name = "ETA")]
    pub ballast_loss_factor: Option<f64>,
    /// Lowest frequency, Hz.
    #[arg(long, default_value_t = 10.0)]
    pub from_hz: f64,
    /// Highest frequency, Hz.
    #[arg(long, default_value_t = 3000.0)]
    pub to_hz: f64,
    /// Frequencies per decade (log spacing).
    #[arg(long, default_value_t = 60)]
    pub per_decade: usize,
    /// Track: evaluate the reduced (modal) model used for time stepping instead of the full
    /// FE model (valid below the modal cutoff, 2500 Hz for the presets).
    #[arg(long)]
    pub reduced: bool,
    /// Also write a log-log SVG plot of |H| to this path (nothing is written without it).
    #[arg(long, value_name = "PATH")]
    pub svg: Option<PathBuf>,
}

#[derive(Debug, clap::Args)]
pub struct ModesArgs {
    /// Wheelset: a preset (c20-like) or a JSON file with a scenario in its wire form, whose
    /// wheelset is built as the time-domain passage builds it.
    #[arg(long, value_name = "PRESET|FILE")]
    pub wheelset: String,
    /// Highest frequency listed, Hz.
    #[arg(long, default_value_t = 1500.0)]
    pub to_hz: f64,
}

struct Curve {
    name: String,
    values: Vec<faer::c64>,
}

fn log_freqs(from: f64, to: f64, per_decade: usize) -> anyhow::Result<Vec<f64>> {
    anyhow::ensure!(
        from.is_finite() && to.is_finite() && from > 0.0 && to > from && to <= 20000.0,
        "need 0 < --from-hz < --to-hz <= 20000 (got {from}, {to})"
    );
    anyhow::ensure!(
        (2..=1000).contains(&per_decade),
        "--per-decade must be in 2..=1000"
    );
    let n = ((to / from).log10() * per_decade as f64).ceil() as usize;
    Ok((0..=n)
        .map(|i| from * (to / from).powf(i as f64 / n as f64))
        .collect())
}

/// A scenario request in wire form read from `path`, resolved (every field ranged).
fn load_scenario(path: &std::path::Path) -> anyhow::Result<Scenario> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let req: ScenarioRequest = serde_json::from_str(&text).with_context(|| {
        format!(
            "{}: not a scenario in wire form ({{\"preset\", \"overrides\", \"outputs\"}})",
            path.display()
        )
    })?;
    scenario::resolve(&req).map_err(|e| match e {
        ScenarioError::Invalid(fields) => {
            let lines: Vec<String> = fields
                .iter()
                .map(|f| match &f.allowed {
                    Some(a) => format!("  {}: {} (allowed: {a})", f.field, f.message),
                    None => format!("  {}: {}", f.field, f.message),
                })
                .collect();
            anyhow::anyhow!(
                "{}: invalid scenario:\n{}",
                path.display(),
                lines.join("\n")
            )
        }
        other => anyhow::anyhow!("{}: {other}", path.display()),
    })
}

/// The track named by --track (preset or scenario file) with the loss factors asked for.
fn track_model(arg: &str, args: &ReceptanceArgs) -> anyhow::Result<TrackModel> {
    let path = std::path::Path::new(arg);
    let mut params = if path.is_file() {
        crate::engine::passage::track_params(&load_scenario(path)?)?
    } else {
        TrackParams::preset(arg)?
    };
    params.pad_loss_factor = args.pad_loss_factor;
    params.ballast_loss_factor = args.ballast_loss_factor;
    Ok(TrackModel::new(params)?)
}

/// The wheelset named by --wheelset: a preset, or a scenario file's wheelset as the
/// time-domain passage builds it (the C20-like FE wheelset, rotating at the scenario's speed
/// times the `wheel_rotation` effect's gyroscopic factor when that effect is on).
fn wheelset_model(arg: &str) -> anyhow::Result<WheelsetModel> {
    let path = std::path::Path::new(arg);
    if !path.is_file() {
        return Ok(WheelsetModel::from_preset(arg)?);
    }
    let s = load_scenario(path)?;
    let mut p = WheelsetParams::c20_like();
    if let Some(e) = s.effect("wheel_rotation") {
        p.rolling_speed_m_s = (s.speed_m_s() * e.get("gyroscopic_factor")).clamp(0.0, 100.0);
    }
    Ok(WheelsetModel::new(p)?)
}

pub fn receptance(args: ReceptanceArgs) -> anyhow::Result<ExitCode> {
    let freqs = log_freqs(args.from_hz, args.to_hz, args.per_decade)?;
    if args.wheelset.is_some()
        && (args.pad_loss_factor.is_some() || args.ballast_loss_factor.is_some())
    {
        anyhow::bail!("--pad-loss-factor and --ballast-loss-factor apply to a --track");
    }
    let (title, curves) = match (&args.track, &args.wheelset) {
        (Some(name), None) => {
            let t = track_model(name, &args)?;
            let mid = t.rail_point(0, t.middle_midspan_x_m())?;
            let sl = t.rail_point(0, t.middle_sleeper_x_m())?;
            let mut curves = Vec::new();
            for (dir, d) in [
                (TrackDirection::Vertical, "vert"),
                (TrackDirection::Lateral, "lat"),
            ] {
                for (label, a, b) in [
                    ("point mid-span", &mid, &mid),
                    ("point sleeper", &sl, &sl),
                    ("transfer sleeper<-mid", &sl, &mid),
                ] {
                    let values = if args.reduced {
                        freqs
                            .iter()
                            .map(|f| t.receptance(dir, a, b, *f))
                            .collect::<Result<Vec<_>, _>>()?
                    } else {
                        t.receptance_full(dir, a, b, &freqs)?
                    };
                    curves.push(Curve {
                        name: format!("{d} {label}"),
                        values,
                    });
                }
            }
            let model = match (args.reduced, args.pad_loss_factor, args.ballast_loss_factor) {
                (true, ..) => "reduced modal model".to_string(),
                (false, None, None) => "full FE model".to_string(),
                (false, pad, ballast) => format!(
                    "full FE model, loss factors pad {} / ballast {}",
                    pad.map_or("viscous".into(), |e| e.to_string()),
                    ballast.map_or("viscous".into(), |e| e.to_string())
                ),
            };
            (
                format!("track {name}: rail 0 receptance (m/N), {model}"),
                curves,
            )
        }
        (None, Some(name)) => {
            let w = wheelset_model(name)?;
            let mut curves = Vec::new();
            for (label, a, b) in [
                (
                    "vert point w0",
                    (0, WheelDirection::Vertical),
                    (0, WheelDirection::Vertical),
                ),
                (
                    "lat point w0",
                    (0, WheelDirection::Lateral),
                    (0, WheelDirection::Lateral),
                ),
                (
                    "vert transfer w1<-w0",
                    (1, WheelDirection::Vertical),
                    (0, WheelDirection::Vertical),
                ),
                (
                    "lat transfer w1<-w0",
                    (1, WheelDirection::Lateral),
                    (0, WheelDirection::Lateral),
                ),
                (
                    "vert<-lat w0",
                    (0, WheelDirection::Vertical),
                    (0, WheelDirection::Lateral),
                ),
            ] {
                let values = freqs
                    .iter()
                    .map(|f| w.receptance(a, b, *f))
                    .collect::<Result<Vec<_>, _>>()?;
                curves.push(Curve {
                    name: label.to_string(),
                    values,
                });
            }
            (
                format!("wheelset {name}: contact-point receptance (m/N)"),
                curves,
            )
        }
        _ => anyhow::bail!(
            "give exactly one of --track ({}) or --wheelset ({})",
            TRACK_PRESETS.join("|"),
            WHEELSET_PRESETS.join("|")
        ),
    };
    let mut out = String::new();
    writeln!(out, "# {title}; magnitude m/N and phase deg")?;
    write!(out, "{:>10}", "freq_hz")?;
    for c in &curves {
        write!(out, " | {:>26}", c.name)?;
    }
    writeln!(out)?;
    for (i, f) in freqs.iter().enumerate() {
        write!(out, "{f:>10.2}")?;
        for c in &curves {
            let h = c.values[i];
            write!(
                out,
                " | {:>14.4e} {:>+11.1}",
                h.norm(),
                h.arg().to_degrees()
            )?;
        }
        writeln!(out)?;
    }
    print!("{out}");
    if let Some(path) = args.svg {
        std::fs::write(&path, svg_plot(&title, &freqs, &curves))?;
        eprintln!("wrote {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// Escapes text for XML.
fn xml(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// A log–log plot of |H| for each curve, written by hand (no plotting crate).
fn svg_plot(title: &str, freqs: &[f64], curves: &[Curve]) -> String {
    let title = xml(title);
    let (w, h) = (900.0, 560.0);
    let (l, r, t, b) = (90.0, 230.0, 40.0, 60.0);
    let pw = w - l - r;
    let ph = h - t - b;
    let fmin = freqs[0].log10().floor();
    let fmax = freqs[freqs.len() - 1].log10().ceil();
    let mags: Vec<f64> = curves
        .iter()
        .flat_map(|c| c.values.iter().map(|v| v.norm()))
        .filter(|m| *m > 0.0 && m.is_finite())
        .collect();
    let ymin = mags
        .iter()
        .cloned()
        .fold(f64::INFINITY, f64::min)
        .log10()
        .floor();
    let ymax = mags
        .iter()
        .cloned()
        .fold(f64::NEG_INFINITY, f64::max)
        .log10()
        .ceil();
    let xs = |f: f64| l + (f.log10() - fmin) / (fmax - fmin) * pw;
    let ys = |m: f64| t + (ymax - m.log10()) / (ymax - ymin).max(1.0) * ph;
    let colors = [
        "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf",
    ];
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r#"<rect width="{w}" height="{h}" fill="white"/>"#);
    let _ = writeln!(s, r#"<text x="{l}" y="24" font-size="15">{title}</text>"#);
    // decade grid
    let mut d = fmin as i32;
    while d as f64 <= fmax {
        for k in 1..10 {
            let f = (k as f64) * 10f64.powi(d);
            if f.log10() > fmax + 1e-9 {
                break;
            }
            let x = xs(f);
            let (sw, col) = if k == 1 { (1.0, "#999") } else { (0.5, "#ddd") };
            let _ = writeln!(
                s,
                r#"<line x1="{x:.1}" y1="{t}" x2="{x:.1}" y2="{:.1}" stroke="{col}" stroke-width="{sw}"/>"#,
                t + ph
            );
            if k == 1 {
                let _ = writeln!(
                    s,
                    r#"<text x="{x:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
                    t + ph + 18.0,
                    f
                );
            }
        }
        d += 1;
    }
    let mut e = ymin as i32;
    while e as f64 <= ymax {
        let y = ys(10f64.powi(e));
        let _ = writeln!(
            s,
            r##"<line x1="{l}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="#999" stroke-width="1"/>"##,
            l + pw
        );
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="end">1e{e}</text>"#,
            l - 6.0,
            y + 4.0
        );
        e += 1;
    }
    let _ = writeln!(
        s,
        r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">frequency (Hz)</text>"#,
        l + pw / 2.0,
        h - 18.0
    );
    let _ = writeln!(
        s,
        r#"<text x="20" y="{:.1}" transform="rotate(-90 20 {:.1})" text-anchor="middle">|receptance| (m/N)</text>"#,
        t + ph / 2.0,
        t + ph / 2.0
    );
    for (i, c) in curves.iter().enumerate() {
        let col = colors[i % colors.len()];
        let pts: Vec<String> = freqs
            .iter()
            .zip(&c.values)
            .filter(|(_, v)| v.norm() > 0.0 && v.norm().is_finite())
            .map(|(f, v)| format!("{:.1},{:.1}", xs(*f), ys(v.norm())))
            .collect();
        let _ = writeln!(
            s,
            r#"<polyline fill="none" stroke="{col}" stroke-width="1.6" points="{}"/>"#,
            pts.join(" ")
        );
        let ly = t + 10.0 + 20.0 * i as f64;
        let _ = writeln!(
            s,
            r#"<line x1="{:.1}" y1="{ly:.1}" x2="{:.1}" y2="{ly:.1}" stroke="{col}" stroke-width="2"/>"#,
            l + pw + 12.0,
            l + pw + 36.0
        );
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}">{}</text>"#,
            l + pw + 42.0,
            ly + 4.0,
            xml(&c.name)
        );
    }
    let _ = writeln!(
        s,
        r#"<rect x="{l}" y="{t}" width="{pw}" height="{ph}" fill="none" stroke="black"/>"#
    );
    s.push_str("</svg>\n");
    s
}

pub fn modes(args: ModesArgs) -> anyhow::Result<ExitCode> {
    let w = wheelset_model(&args.wheelset)?;
    println!(
        "# wheelset {}: modes of the suspended wheelset (mass {:.0} kg); descriptions derived from the shapes",
        args.wheelset,
        w.total_mass_kg()
    );
    println!(
        "{:>4} {:>10} {:>12} {:>9} {:>9}  description (of the suspended mode)",
        "n", "freq_hz", "free-free_hz", "symmetry", "elastic"
    );
    for (i, m) in w.modes().iter().enumerate() {
        if m.freq_hz > args.to_hz {
            break;
        }
        // the free–free mode with the same shape-derived description, if any
        let ff = w
            .free_free_modes()
            .iter()
            .find(|f| f.description == m.description)
            .map(|f| format!("{:.1}", f.freq_hz))
            .unwrap_or_else(|| "-".to_string());
        println!(
            "{:>4} {:>10.1} {:>12} {:>+9.3} {:>9.3}  {}",
            i + 1,
            m.freq_hz,
            ff,
            m.symmetry_index,
            m.elastic_fraction,
            m.description
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// `corrugation bench structures`: build times and the cost of one step of the reduced
/// track (two rails, 60 bays) plus two flexible wheelsets with four moving contact points.
pub fn bench() -> anyhow::Result<ExitCode> {
    let t0 = Instant::now();
    let track = Arc::new(TrackModel::from_preset("bv50-ballasted-metro")?);
    let t_track = t0.elapsed();
    let t1 = Instant::now();
    let ws = Arc::new(WheelsetModel::c20_like()?);
    let t_ws = t1.elapsed();
    let dt = 1e-5;
    let mut sys = StructureSystem::new(track.clone(), &[ws.clone(), ws.clone()], dt)?;
    let v = 30.0 / 3.6;
    let x0 = track.middle_sleeper_x_m() - 5.0;
    let wheelbase = 2.2;
    let steps = 50_000;
    let t2 = Instant::now();
    let cpu0 = thread_cpu_ns();
    let mut checksum = 0.0;
    for k in 0..steps {
        let time = k as f64 * dt;
        let mut rail = [RailLoad {
            rail: 0,
            x_m: 0.0,
            vertical_n: 0.0,
            lateral_n: 0.0,
        }; 4];
        let mut wheel = [WheelLoad {
            wheelset: 0,
            wheel: 0,
            longitudinal_n: 0.0,
            lateral_n: 0.0,
            vertical_n: 0.0,
        }; 4];
        for axle in 0..2 {
            for side in 0..2 {
                let x = x0 + v * time + axle as f64 * wheelbase;
                let m = sys.rail_motion(side, x)?;
                let wm = sys.wheel_motion(axle, side)?;
                // A linear contact spring closes the loop so that the figure includes reads.
                let fz = 5e4 + 1e9 * (wm.vertical_m - m.vertical_m);
                let fy = 1e4 + 1e8 * (wm.lateral_m - m.lateral_m);
                let i = 2 * axle + side;
                rail[i] = RailLoad {
                    rail: side,
                    x_m: x,
                    vertical_n: fz,
                    lateral_n: fy,
                };
                wheel[i] = WheelLoad {
                    wheelset: axle,
                    wheel: side,
                    longitudinal_n: 0.0,
                    lateral_n: -fy,
                    vertical_n: -fz,
                };
                checksum += fz;
            }
        }
        sys.step(&rail, &wheel)?;
    }
    let t_steps = t2.elapsed();
    let cpu_ns = thread_cpu_ns().zip(cpu0).map(|(b, a)| b.saturating_sub(a));
    let pm = track.rail_point(0, track.middle_midspan_x_m())?;
    let g_rail = sys.rail_step_flexibility(TrackDirection::Vertical, &pm, &pm);
    let g_wheel = sys.wheel_step_flexibility(
        0,
        (0, WheelDirection::Vertical),
        (0, WheelDirection::Vertical),
    )?;
    let r_rail: f64 = [
        crate::engine::track::RailPhase::InPhase,
        crate::engine::track::RailPhase::AntiPhase,
    ]
    .iter()
    .map(|&ph| {
        let m = pm.map(TrackDirection::Vertical, ph);
        0.5 * track
            .half(TrackDirection::Vertical, ph)
            .modal
            .residual_flexibility(m, m)
    })
    .sum();
    let per_step_us = t_steps.as_secs_f64() / steps as f64 * 1e6;
    let cpu_per_step = cpu_ns
        .map(|ns| format!("{:.2} us/step CPU", ns as f64 / 1e3 / steps as f64))
        .unwrap_or_else(|| "CPU time n/a".to_string());
    println!("structures benchmark (this build's profile)");
    println!(
        "  track bv50-ballasted-metro build: {:.2} s ({} + {} real modes kept <= {} Hz)",
        t_track.as_secs_f64(),
        track.kept_modes(TrackDirection::Vertical),
        track.kept_modes(TrackDirection::Lateral),
        track.params().modal_cutoff_hz
    );
    println!(
        "  wheelset c20-like build: {:.3} s ({} modes)",
        t_ws.as_secs_f64(),
        ws.modal().n_real_modes()
    );
    println!(
        "  {} steps (dt {} s, 2 wheelsets, 4 moving contacts, {} complex modes): {:.3} s wall = {:.2} us/step wall, {} (checksum {:.3e})",
        steps,
        dt,
        sys.n_complex_modes(),
        t_steps.as_secs_f64(),
        per_step_us,
        cpu_per_step,
        checksum
    );
    println!(
        "  vertical mid-span rail: static residual flexibility {r_rail:.3e} m/N, step flexibility {g_rail:.3e} m/N; wheel 0 step flexibility {g_wheel:.3e} m/N"
    );
    Ok(ExitCode::SUCCESS)
}

/// CPU time of this thread in ns from /proc/thread-self/schedstat (Linux), so that the
/// figure is meaningful on a shared, oversubscribed machine; None elsewhere.
fn thread_cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}
