//! `corrugation curving` (issue 3): steady-state curving of a bogie, one case as JSON or a
//! radius/speed sweep as a table, optionally with an SVG curving diagram; and
//! `corrugation bench curving`.

use std::fmt::Write as _;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, bail};

use crate::engine::bogie::curving::{
    Bogie, CreepLaw, CurvingCase, CurvingSolution, DEFAULT_GAUGE_FACE_BOUNDARY_RAD, FrictionZones,
    Position, RailSide, solve, solve_with_fallback, sweep,
};
use crate::engine::geometry::{ContactGeometry, LayoutParams};
use crate::engine::profile::{RailProfile, WheelProfile};

#[derive(Debug, clap::Args)]
pub struct CurvingArgs {
    /// Bogie preset (`c20`: the C20-like metro bogie, reference/presets.md §7).
    #[arg(long, default_value = "c20")]
    pub preset: String,
    /// Curve radius (m). The high rail is the outer one.
    #[arg(long, default_value_t = 125.0)]
    pub radius_m: f64,
    /// Vehicle speed (km/h).
    #[arg(long, default_value_t = 32.5)]
    pub speed_km_h: f64,
    /// Friction of the low rail and the high-rail crown (dry 0.6; 0.3 with a friction
    /// modifier).
    #[arg(long, default_value_t = 0.6)]
    pub friction: f64,
    /// Friction of the high-rail gauge face (lubricated 0.1).
    #[arg(long, default_value_t = 0.1)]
    pub gauge_face_friction: f64,
    /// Scale on the primary longitudinal stiffness (0.01 = the thesis's soft bogie).
    #[arg(long, default_value_t = 1.0)]
    pub primary_long_scale: f64,
    /// Scale on the secondary (air-spring) longitudinal stiffness, i.e. on the car body's yaw
    /// restraint of the frame; 0 switches the car body's yaw moment off.
    #[arg(long, default_value_t = 1.0)]
    pub secondary_long_scale: f64,
    /// Contact angle (rad) at the middle of the crown → lubricated gauge-face blend
    /// (±0.15 rad around it). Default 0.39: the blend starts where the BV50 R13 gauge-corner
    /// arc begins (bogie::curving::DEFAULT_GAUGE_FACE_BOUNDARY_RAD).
    #[arg(long, default_value_t = DEFAULT_GAUGE_FACE_BOUNDARY_RAD)]
    pub gauge_face_min_contact_angle_rad: f64,
    /// Track gauge on the curve (mm), 1430–1470. Default: nominal 1435 mm.
    #[arg(long, conflicts_with = "curve_gauge_table")]
    pub gauge_mm: Option<f64>,
    /// Widen the gauge by the EisbBBV §12(4) curve table of the radius (1435 mm from 150 m,
    /// 1440 mm from 125 m, 1445 mm below; a [V] analogue, SL's own value is unknown).
    #[arg(long)]
    pub curve_gauge_table: bool,
    /// Driving moment on each wheelset (kN·m); negative brakes.
    #[arg(long, default_value_t = 0.0)]
    pub traction_moment_knm: f64,
    /// Cant (mm). Default: the `stockholm-r120` growth preset's, 60 mm (presets.md §7 [U]),
    /// so a curving case and a growth run of the same curve agree; the thesis's curving
    /// figures used the equilibrium cant of 31 km/h at R = 125 m, 91 mm.
    #[arg(long)]
    pub cant_mm: Option<f64>,
    /// Rail profile: bv50 (thesis) or 60e1.
    #[arg(long, default_value = "bv50")]
    pub rail: String,
    /// Rail inclination as 1:N.
    #[arg(long, default_value_t = 40.0)]
    pub rail_inclination_one_in: f64,
    /// Creep law: fastsim (default) or polach.
    #[arg(long, default_value = "fastsim")]
    pub creep_law: String,
    /// Sweep radius and speed together instead of one case; prints a table.
    #[arg(long)]
    pub sweep: bool,
    /// Sweep: first radius (m).
    #[arg(long, default_value_t = 100.0)]
    pub radius_from_m: f64,
    /// Sweep: last radius (m).
    #[arg(long, default_value_t = 300.0)]
    pub radius_to_m: f64,
    /// Sweep: radius step (m).
    #[arg(long, default_value_t = 25.0)]
    pub radius_step_m: f64,
    /// Sweep: speed at the first radius (km/h).
    #[arg(long, default_value_t = 30.0)]
    pub speed_from_km_h: f64,
    /// Sweep: speed increment per radius step (km/h).
    #[arg(long, default_value_t = 2.5)]
    pub speed_step_km_h: f64,
    /// Write an SVG curving diagram (normalised creep forces in the friction circle).
    #[arg(long)]
    pub svg: Option<std::path::PathBuf>,
    /// Print JSON for machines instead of the table: one case as a pretty JSON document,
    /// a sweep as one JSON line per case (a failed case as `{"radius_m", "speed_km_h",
    /// "error"}`).
    #[arg(long)]
    pub json: bool,
    /// Joint consistency search (issue 3): a Latin hypercube of --sets parameter sets over
    /// the documented ranges of the unverified bogie parameters, every thesis curving trend
    /// evaluated per set (engine::bogie::consistency). Run in release: 9 solves per set.
    #[arg(long)]
    pub consistency: bool,
    /// Consistency search: number of sets.
    #[arg(long, default_value_t = 300)]
    pub sets: usize,
    /// Consistency search: seed of the Latin hypercube.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Consistency search: worker threads (the machine is shared: keep ≤ 2).
    #[arg(long, default_value_t = 2)]
    pub threads: usize,
    /// Consistency search: write every set's evaluation as JSON lines to this file.
    #[arg(long)]
    pub consistency_out: Option<std::path::PathBuf>,
}

fn build(args: &CurvingArgs) -> anyhow::Result<(Bogie, ContactGeometry)> {
    let mut bogie = Bogie::preset(&args.preset)
        .with_context(|| format!("unknown preset `{}` (known: c20)", args.preset))?
        .with_primary_long_scale(args.primary_long_scale)?;
    if !(0.0..=100.0).contains(&args.secondary_long_scale) {
        bail!("--secondary-long-scale must be in 0..=100");
    }
    bogie.secondary_kx_n_per_m *= args.secondary_long_scale;
    let rail = match args.rail.as_str() {
        "bv50" => RailProfile::bv50(),
        "60e1" | "uic60" => RailProfile::uic60_60e1(),
        other => bail!("unknown rail `{other}` (known: bv50, 60e1)"),
    };
    if args.rail_inclination_one_in.is_nan() || args.rail_inclination_one_in < 10.0 {
        bail!("--rail-inclination-one-in must be >= 10");
    }
    let layout = LayoutParams {
        rail_inclination_rad: (1.0 / args.rail_inclination_one_in).atan(),
        ..LayoutParams::default()
    };
    let geometry = ContactGeometry::new(WheelProfile::s1002(), rail, layout)?;
    Ok((bogie, geometry))
}

/// The unmodified preset: the start of the fallback continuation.
fn reference(args: &CurvingArgs) -> anyhow::Result<Bogie> {
    Bogie::preset(&args.preset).with_context(|| format!("unknown preset `{}`", args.preset))
}

fn case(args: &CurvingArgs, radius_m: f64, speed_km_h: f64) -> anyhow::Result<CurvingCase> {
    let mut c = CurvingCase::new(radius_m, speed_km_h / 3.6);
    c.cant_m = cant_mm(args)? * 1e-3;
    c.friction = FrictionZones {
        high_rail_gauge_face: args.gauge_face_friction,
        gauge_face_min_contact_angle_rad: args.gauge_face_min_contact_angle_rad,
        ..FrictionZones::dry(args.friction)
    };
    c.traction_moment_nm = args.traction_moment_knm * 1e3;
    c.gauge_override_m = args.gauge_mm.map(|g| g * 1e-3);
    if args.curve_gauge_table {
        c = c.with_curve_gauge_table();
    }
    c.creep_law = match args.creep_law.as_str() {
        "fastsim" => CreepLaw::Fastsim { n: 16 },
        "polach" => CreepLaw::Polach,
        other => bail!("unknown creep law `{other}` (known: fastsim, polach)"),
    };
    Ok(c)
}

/// The cant asked for, else the `stockholm-r120` preset's (read from the preset itself).
fn cant_mm(args: &CurvingArgs) -> anyhow::Result<f64> {
    let cant = match args.cant_mm {
        Some(c) => c,
        None => crate::engine::presets::resolve_preset("stockholm-r120")
            .and_then(|p| p["cant_mm"].as_f64())
            .context("the stockholm-r120 preset has no cant_mm")?,
    };
    if !(0.0..=200.0).contains(&cant) {
        bail!("--cant-mm must be in 0..=200 (got {cant})");
    }
    Ok(cant)
}

pub fn run(args: CurvingArgs) -> anyhow::Result<ExitCode> {
    if args.consistency {
        return consistency(&args);
    }
    let (bogie, geometry) = build(&args)?;
    if !args.sweep {
        let sol = solve_with_fallback(
            &bogie,
            &geometry,
            &case(&args, args.radius_m, args.speed_km_h)?,
            &reference(&args)?,
        )?;
        if args.json {
            println!("{}", serde_json::to_string_pretty(&sol)?);
        } else {
            print!("{}", case_report(&sol));
        }
        if let Some(path) = &args.svg {
            std::fs::write(path, curving_diagram_svg(std::slice::from_ref(&sol)))
                .with_context(|| format!("write {}", path.display()))?;
        }
        return Ok(ExitCode::SUCCESS);
    }
    if args.radius_step_m.is_nan()
        || args.radius_step_m <= 0.0
        || args.radius_to_m.is_nan()
        || args.radius_to_m < args.radius_from_m
    {
        bail!("sweep needs --radius-step-m > 0 and --radius-to-m >= --radius-from-m");
    }
    let n = ((args.radius_to_m - args.radius_from_m) / args.radius_step_m + 1e-9).floor() as usize;
    let mut cases = Vec::new();
    for k in 0..=n {
        let r = args.radius_from_m + k as f64 * args.radius_step_m;
        let v = args.speed_from_km_h + k as f64 * args.speed_step_km_h;
        cases.push(case(&args, r, v)?);
    }
    let results = sweep(&bogie, &geometry, &cases, &reference(&args)?);
    let mut sols = Vec::new();
    if !args.json {
        println!("{}", table_header());
    }
    for (c, res) in cases.iter().zip(results) {
        match (res, args.json) {
            (Ok(sol), json) => {
                if json {
                    println!("{}", serde_json::to_string(&sol)?);
                } else {
                    println!("{}", table_row(&sol));
                }
                sols.push(sol);
            }
            (Err(e), true) => println!(
                "{}",
                serde_json::json!({
                    "radius_m": c.radius_m,
                    "speed_km_h": c.speed_m_s * 3.6,
                    "error": e.to_string(),
                })
            ),
            (Err(e), false) => {
                println!("{:6.0} {:6.1}  failed: {e}", c.radius_m, c.speed_m_s * 3.6)
            }
        }
    }
    if let Some(path) = &args.svg {
        std::fs::write(path, curving_diagram_svg(&sols))
            .with_context(|| format!("write {}", path.display()))?;
        eprintln!("wrote {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// One case for a person: the case, the bogie's position, and a table of the contacts
/// (wheelset, rail, zone, contact angle, normal and creep forces, traction ratio, direction,
/// stick fraction, sliding state). `--json` gives every field.
pub fn case_report(sol: &CurvingSolution) -> String {
    let c = &sol.case;
    let f = &c.friction;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Steady curving: R {:.0} m, {:.1} km/h, cant {:.0} mm, gauge {:.0} mm, \
         µ {} (high-rail gauge face {})",
        c.radius_m,
        c.speed_m_s * 3.6,
        c.cant_m * 1e3,
        sol.gauge_m * 1e3,
        f.low_rail,
        f.high_rail_gauge_face
    );
    let _ = writeln!(
        s,
        "unbalanced lateral acceleration {:+.3} m/s² (equilibrium speed {:.1} km/h); \
         {} iterations, residual {:.1e}",
        sol.unbalanced_lateral_acceleration_m_s2,
        sol.equilibrium_speed_m_s * 3.6,
        sol.iterations,
        sol.residual
    );
    let _ = writeln!(
        s,
        "frame: lateral {:+.2} mm, yaw {:+.2} mrad\n",
        sol.frame_lateral_m * 1e3,
        sol.frame_yaw_rad * 1e3
    );
    let _ = writeln!(
        s,
        "{:<9} {:>8} {:>8} {:>9} {:>10} {:>10}",
        "wheelset", "y [mm]", "AoA", "roll", "Fy high", "Fy low"
    );
    let _ = writeln!(
        s,
        "{:<9} {:>8} {:>8} {:>9} {:>10} {:>10}",
        "", "(+ high)", "[mrad]", "[mrad]", "[kN]", "[kN]"
    );
    for w in &sol.wheelsets {
        let _ = writeln!(
            s,
            "{:<9} {:>+8.2} {:>+8.2} {:>+9.3} {:>+10.2} {:>+10.2}",
            position_name(w.position),
            w.lateral_m * 1e3,
            w.angle_of_attack_rad * 1e3,
            w.roll_rad * 1e3,
            w.lateral_force_high_n * 1e-3,
            w.lateral_force_low_n * 1e-3
        );
    }
    let _ = writeln!(
        s,
        "\n{:<9} {:<4} {:<10} {:>6} {:>7} {:>8} {:>8} {:>5} {:>6} {:>6} {:>6}  state",
        "wheelset",
        "rail",
        "zone",
        "γ[°]",
        "N[kN]",
        "Fξ[kN]",
        "Fη[kN]",
        "µ",
        "F/N",
        "θ[°]",
        "stick"
    );
    for w in &sol.wheelsets {
        for k in &w.contacts {
            let _ = writeln!(
                s,
                "{:<9} {:<4} {:<10} {:>6.1} {:>7.2} {:>+8.2} {:>+8.2} {:>5.2} {:>6.3} {:>+6.0} {:>6.2}  {}",
                position_name(w.position),
                match k.rail {
                    RailSide::High => "high",
                    RailSide::Low => "low",
                },
                match k.zone {
                    crate::engine::bogie::curving::Zone::Crown => "crown",
                    crate::engine::bogie::curving::Zone::GaugeFace => "gauge face",
                },
                k.contact_angle_rad.to_degrees(),
                k.normal_force_n * 1e-3,
                k.force_longitudinal_n * 1e-3,
                k.force_lateral_n * 1e-3,
                k.friction,
                k.traction_ratio,
                k.phase_rad.to_degrees(),
                k.adhesion_fraction,
                if k.sliding { "sliding" } else { "adhesion" }
            );
        }
    }
    s
}

fn position_name(p: Position) -> &'static str {
    match p {
        Position::Leading => "leading",
        Position::Trailing => "trailing",
    }
}

fn table_header() -> String {
    format!(
        "{:>6} {:>6} {:>6} | {:>7} {:>7} {:>7} | {:>7} {:>7} | {:>6} {:>6} {:>6} {:>6} | {:>7} {:>7} | {:>5}",
        "R m",
        "V km/h",
        "gauge",
        "y1 mm",
        "aoa1",
        "aoa2",
        "Fy1h kN",
        "Fy1l kN",
        "TR1h",
        "TR1l",
        "TR2h",
        "TR2l",
        "Fx2h kN",
        "Fx2l kN",
        "slide"
    )
}

/// The main (largest-load) contact of a wheelset on one rail.
fn main_contact(
    sol: &CurvingSolution,
    w: usize,
    rail: RailSide,
) -> Option<&crate::engine::bogie::curving::ContactResult> {
    sol.wheelsets[w]
        .contacts
        .iter()
        .filter(|c| c.rail == rail)
        .max_by(|a, b| a.normal_force_n.total_cmp(&b.normal_force_n))
}

fn table_row(sol: &CurvingSolution) -> String {
    let l = &sol.wheelsets[0];
    let t = &sol.wheelsets[1];
    let tr = |w: usize, r: RailSide| main_contact(sol, w, r).map_or(f64::NAN, |c| c.traction_ratio);
    let fx = |w: usize, r: RailSide| {
        main_contact(sol, w, r).map_or(f64::NAN, |c| c.force_longitudinal_n * 1e-3)
    };
    let fy_creep = |w: usize, r: RailSide| sol.wheelsets[w].lateral_creep_force_n(r) * 1e-3;
    let mut slide = String::new();
    for (w, tag) in [(0, '1'), (1, '2')] {
        for (r, s) in [(RailSide::High, 'h'), (RailSide::Low, 'l')] {
            if main_contact(sol, w, r).is_some_and(|c| c.sliding) {
                let _ = write!(slide, "{tag}{s} ");
            }
        }
    }
    format!(
        "{:6.0} {:6.1} {:6.0} | {:7.2} {:7.2} {:7.2} | {:7.2} {:7.2} | {:6.3} {:6.3} {:6.3} {:6.3} | {:7.2} {:7.2} | {}",
        sol.case.radius_m,
        sol.case.speed_m_s * 3.6,
        sol.gauge_m * 1e3,
        l.lateral_m * 1e3,
        l.angle_of_attack_rad * 1e3,
        t.angle_of_attack_rad * 1e3,
        fy_creep(0, RailSide::High),
        fy_creep(0, RailSide::Low),
        tr(0, RailSide::High),
        tr(0, RailSide::Low),
        tr(1, RailSide::High),
        tr(1, RailSide::Low),
        fx(1, RailSide::High),
        fx(1, RailSide::Low),
        slide.trim_end()
    )
}

/// Curving diagram: for each solution, the creep force of each main contact normalised by its
/// normal force, (F_ξ/N, F_η/N), drawn inside the friction circles; the angle of the point is
/// the phase θ and its distance the traction ratio. Hand-written SVG.
pub fn curving_diagram_svg(sols: &[CurvingSolution]) -> String {
    let (w, h) = (760.0, 560.0);
    let (cx, cy, scale) = (280.0, 290.0, 380.0); // 1.0 traction ratio = 380 px
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="20" y="24" font-size="15">Curving diagram: creep force / normal force, θ = atan(Fη/Fξ)</text>"#
    );
    for mu in [0.1, 0.3, 0.6] {
        let _ = writeln!(
            s,
            r##"<circle cx="{cx}" cy="{cy}" r="{:.1}" fill="none" stroke="#999" stroke-dasharray="4 3"/><text x="{:.1}" y="{:.1}" fill="#666">µ={mu}</text>"##,
            mu * scale,
            cx + mu * scale * 0.71 + 3.0,
            cy - mu * scale * 0.71 - 3.0
        );
    }
    let _ = writeln!(
        s,
        r##"<line x1="{:.0}" y1="{cy}" x2="{:.0}" y2="{cy}" stroke="#444"/><line x1="{cx}" y1="{:.0}" x2="{cx}" y2="{:.0}" stroke="#444"/>"##,
        cx - 0.7 * scale,
        cx + 0.7 * scale,
        cy - 0.7 * scale,
        cy + 0.7 * scale
    );
    let _ = writeln!(
        s,
        r#"<text x="{:.0}" y="{:.0}">Fξ/N</text><text x="{:.0}" y="{:.0}">Fη/N</text>"#,
        cx + 0.7 * scale - 30.0,
        cy - 6.0,
        cx + 6.0,
        cy - 0.7 * scale + 12.0
    );
    let series = [
        (0, RailSide::High, "#d62728", "leading, high rail"),
        (0, RailSide::Low, "#1f77b4", "leading, low rail"),
        (1, RailSide::High, "#ff7f0e", "trailing, high rail"),
        (1, RailSide::Low, "#2ca02c", "trailing, low rail"),
    ];
    for (k, (wi, rail, colour, label)) in series.iter().enumerate() {
        let mut pts = Vec::new();
        for sol in sols {
            if let Some(c) = main_contact(sol, *wi, *rail) {
                let x = cx + c.force_longitudinal_n / c.normal_force_n * scale;
                let y = cy - c.force_lateral_n / c.normal_force_n * scale;
                pts.push((x, y, sol.case.radius_m, c.sliding));
            }
        }
        let path: Vec<String> = pts
            .iter()
            .map(|p| format!("{:.1},{:.1}", p.0, p.1))
            .collect();
        if pts.len() > 1 {
            let _ = writeln!(
                s,
                r#"<polyline points="{}" fill="none" stroke="{colour}" stroke-width="1.5"/>"#,
                path.join(" ")
            );
        }
        for (x, y, r, sliding) in &pts {
            let fill = if *sliding { *colour } else { "white" };
            let _ = writeln!(
                s,
                r#"<circle cx="{x:.1}" cy="{y:.1}" r="4" fill="{fill}" stroke="{colour}"><title>{label}, R = {r:.0} m{}</title></circle>"#,
                if *sliding { ", full sliding" } else { "" }
            );
        }
        if let (Some(first), Some(last)) = (pts.first(), pts.last()) {
            let _ = writeln!(
                s,
                r#"<text x="{:.1}" y="{:.1}" fill="{colour}" font-size="10">{:.0}</text><text x="{:.1}" y="{:.1}" fill="{colour}" font-size="10">{:.0}</text>"#,
                first.0 + 5.0,
                first.1 - 5.0,
                first.2,
                last.0 + 5.0,
                last.1 - 5.0,
                last.2
            );
        }
        let ly = 60.0 + 20.0 * k as f64;
        let _ = writeln!(
            s,
            r#"<circle cx="590" cy="{ly}" r="4" fill="{colour}"/><text x="600" y="{:.0}">{label}</text>"#,
            ly + 4.0
        );
    }
    let _ = writeln!(
        s,
        r#"<text x="580" y="160" font-size="11">filled = full sliding</text><text x="580" y="176" font-size="11">labels: radius (m)</text>"#
    );
    // Angle-of-attack table.
    let _ = writeln!(
        s,
        r#"<text x="580" y="210" font-size="12">R (m)   AoA lead / trail (mrad)</text>"#
    );
    for (i, sol) in sols.iter().enumerate().take(16) {
        let lead = sol
            .wheelsets
            .iter()
            .find(|w| w.position == Position::Leading);
        let trail = sol
            .wheelsets
            .iter()
            .find(|w| w.position == Position::Trailing);
        if let (Some(l), Some(t)) = (lead, trail) {
            let _ = writeln!(
                s,
                r#"<text x="580" y="{:.0}" font-size="11">{:5.0}   {:6.2} / {:6.2}</text>"#,
                228.0 + 16.0 * i as f64,
                sol.case.radius_m,
                l.angle_of_attack_rad * 1e3,
                t.angle_of_attack_rad * 1e3
            );
        }
    }
    s.push_str("</svg>\n");
    s
}

/// `corrugation bench curving`: wall time of single solves and of the default sweep.
pub fn bench() -> anyhow::Result<ExitCode> {
    let args = CurvingArgs {
        preset: "c20".into(),
        radius_m: 125.0,
        speed_km_h: 32.5,
        friction: 0.6,
        gauge_face_friction: 0.1,
        primary_long_scale: 1.0,
        secondary_long_scale: 1.0,
        gauge_face_min_contact_angle_rad: DEFAULT_GAUGE_FACE_BOUNDARY_RAD,
        gauge_mm: None,
        curve_gauge_table: false,
        traction_moment_knm: 0.0,
        cant_mm: Some(91.0), // the thesis curving case, so figures stay comparable
        rail: "bv50".into(),
        rail_inclination_one_in: 40.0,
        creep_law: "fastsim".into(),
        sweep: false,
        radius_from_m: 100.0,
        radius_to_m: 300.0,
        radius_step_m: 25.0,
        speed_from_km_h: 30.0,
        speed_step_km_h: 2.5,
        svg: None,
        json: false,
        consistency: false,
        sets: 300,
        seed: 1,
        threads: 2,
        consistency_out: None,
    };
    let (bogie, geometry) = build(&args)?;
    let t0 = Instant::now();
    let rc = geometry.contact_point_table(-10e-3, 10e-3, 200, 0.0)?;
    let dt = t0.elapsed().as_secs_f64();
    println!(
        "contact-point table S1002/BV50, 201 lateral shifts: {:.1} ms ({:.3} ms per shift)",
        dt * 1e3,
        dt * 1e3 / rc.len() as f64
    );
    for law in ["fastsim", "polach"] {
        let a = CurvingArgs {
            creep_law: law.into(),
            ..args_clone(&args)
        };
        let c = case(&a, 125.0, 32.5)?;
        let t0 = Instant::now();
        let sol = solve(&bogie, &geometry, &c);
        let dt = t0.elapsed().as_secs_f64();
        match sol {
            Ok(s) => println!(
                "curving R=125 m, 32.5 km/h, {law}: {:.1} ms, {} iterations, residual {:.2e}",
                dt * 1e3,
                s.iterations,
                s.residual
            ),
            Err(e) => println!(
                "curving R=125 m, {law}: failed after {:.1} ms: {e}",
                dt * 1e3
            ),
        }
    }
    for (scale, mu) in [(1.0, 0.6), (1.0, 0.3), (0.01, 0.6), (0.01, 0.3)] {
        let a = CurvingArgs {
            friction: mu,
            primary_long_scale: scale,
            ..args_clone(&args)
        };
        let (b, _) = build(&a)?;
        let cases = (0..=8)
            .map(|k| case(&a, 100.0 + 25.0 * k as f64, 30.0 + 2.5 * k as f64))
            .collect::<anyhow::Result<Vec<_>>>()?;
        let t0 = Instant::now();
        let out = sweep(&b, &geometry, &cases, &bogie);
        let dt = t0.elapsed().as_secs_f64();
        let ok: Vec<&CurvingSolution> = out.iter().filter_map(|r| r.as_ref().ok()).collect();
        let its: usize = ok.iter().map(|s| s.iterations).sum();
        println!(
            "default sweep (9 cases, fastsim, kx x {scale}, mu {mu}): {:.1} ms total ({:.1} ms per case), {}/9 converged, {its} iterations",
            dt * 1e3,
            dt * 1e3 / 9.0,
            ok.len()
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn args_clone(a: &CurvingArgs) -> CurvingArgs {
    CurvingArgs {
        preset: a.preset.clone(),
        rail: a.rail.clone(),
        creep_law: a.creep_law.clone(),
        svg: a.svg.clone(),
        consistency_out: a.consistency_out.clone(),
        ..*a
    }
}

/// `corrugation curving --consistency`: the joint search of issue 3 (criteria and ranges in
/// engine::bogie::consistency). Prints the preset's evaluation, the pass count per trend and
/// of all trends, the pairwise co-pass counts (which trends exclude each other), Spearman
/// rank correlations of every parameter with every trend margin, and the passing sets with
/// the one closest to the range centres.
fn consistency(args: &CurvingArgs) -> anyhow::Result<ExitCode> {
    use crate::engine::bogie::consistency::{
        N_PARAMS, PARAMETERS, ParameterSet, SetEvaluation, Trend, evaluate, latin_hypercube,
        spearman,
    };
    if args.threads == 0 || args.threads > 8 {
        bail!("--threads must be in 1..=8");
    }
    let geometry = ContactGeometry::s1002_bv50()?;
    let sets = latin_hypercube(args.sets, args.seed)?;
    println!("parameters (documented ranges, engine::bogie::consistency::PARAMETERS):");
    for p in PARAMETERS {
        println!(
            "  {:<27} {:>10.4} .. {:<10.4} {:<5} preset {:.4}",
            p.name, p.low, p.high, p.unit, p.preset
        );
    }
    let t0 = Instant::now();
    let preset = evaluate(&ParameterSet::preset(), &geometry);
    println!("\npreset (before the search):");
    print_evaluation(&preset);
    let n = sets.len();
    let mut evals: Vec<Option<SetEvaluation>> = vec![None; n];
    // Progress on stderr every 10 sets (a 300-set search takes tens of minutes).
    let done = std::sync::atomic::AtomicUsize::new(0);
    std::thread::scope(|scope| {
        let chunks: Vec<_> = (0..args.threads)
            .map(|t| {
                let (sets, geometry, done) = (&sets, &geometry, &done);
                scope.spawn(move || {
                    (t..n)
                        .step_by(args.threads)
                        .map(|i| {
                            let e = evaluate(&sets[i], geometry);
                            let k = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                            if k % 10 == 0 || k == n {
                                eprintln!(
                                    "consistency: {k}/{n} sets evaluated, {:.0} s",
                                    t0.elapsed().as_secs_f64()
                                );
                            }
                            (i, e)
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        for h in chunks {
            for (i, e) in h.join().expect("worker thread") {
                evals[i] = Some(e);
            }
        }
    });
    let evals: Vec<SetEvaluation> = evals.into_iter().flatten().collect();
    let wall = t0.elapsed().as_secs_f64();
    if let Some(path) = &args.consistency_out {
        let mut text = String::new();
        for e in &evals {
            writeln!(text, "{}", serde_json::to_string(e)?)?;
        }
        std::fs::write(path, text).with_context(|| format!("write {}", path.display()))?;
    }
    let nt = Trend::ALL.len();
    println!(
        "\n{} sets (Latin hypercube, seed {}), {} curving solves each, {:.0} s wall on {} threads",
        n,
        args.seed,
        crate::engine::bogie::consistency::CASES.len(),
        wall,
        args.threads
    );
    let all_converged = evals.iter().filter(|e| e.failures.is_empty()).count();
    println!("sets with every solve converged: {all_converged}/{n}");
    println!(
        "\n{:<24} {:>6} {:>6} {:>8}",
        "trend", "pass", "no-cv", "median"
    );
    for (k, t) in Trend::ALL.iter().enumerate() {
        let pass = evals.iter().filter(|e| e.outcomes[k].passed()).count();
        let nocv = evals
            .iter()
            .filter(|e| e.outcomes[k].pass.is_none())
            .count();
        let mut m: Vec<f64> = evals
            .iter()
            .map(|e| e.outcomes[k].metric)
            .filter(|v| !v.is_nan())
            .collect();
        m.sort_by(f64::total_cmp);
        let med = m.get(m.len() / 2).copied().unwrap_or(f64::NAN);
        println!(
            "{:<24} {pass:>6} {nocv:>6} {med:>8.3}  ({})",
            t.label(),
            t.metric_label()
        );
    }
    let all: Vec<&SetEvaluation> = evals.iter().filter(|e| e.passes_all()).collect();
    println!("\nsets passing ALL {nt} trends: {}/{n}", all.len());
    let mut by_count = vec![0usize; nt + 1];
    for e in &evals {
        by_count[e.outcomes.iter().filter(|o| o.passed()).count()] += 1;
    }
    println!("sets by number of trends passed (0..={nt}): {by_count:?}");
    println!("\nco-pass counts (sets passing both the row and the column trend):");
    print!("{:<24}", "");
    for k in 0..nt {
        print!(" {k:>5}");
    }
    println!();
    for (i, t) in Trend::ALL.iter().enumerate() {
        print!("{:<21} {i:>2}", t.label());
        for j in 0..nt {
            let c = evals
                .iter()
                .filter(|e| e.outcomes[i].passed() && e.outcomes[j].passed())
                .count();
            print!(" {c:>5}");
        }
        println!();
    }
    // Sets passing the most trends: which trends they miss.
    let best = by_count.iter().rposition(|&c| c > 0).unwrap_or(0);
    println!("\nsets passing {best} trends (the most), and the trends they miss:");
    for (i, e) in evals.iter().enumerate() {
        if e.outcomes.iter().filter(|o| o.passed()).count() == best {
            let miss: Vec<&str> = e
                .outcomes
                .iter()
                .filter(|o| !o.passed())
                .map(|o| o.trend.label())
                .collect();
            println!("  set {i:>4}: misses {miss:?}");
        }
    }
    println!("\nSpearman rank correlation of each parameter with each trend margin:");
    print!("{:<27}", "");
    for k in 0..nt {
        print!(" {k:>5}");
    }
    println!();
    for (p, par) in PARAMETERS.iter().enumerate().take(N_PARAMS) {
        let x: Vec<f64> = evals.iter().map(|e| e.set.values[p]).collect();
        print!("{:<27}", par.name);
        for k in 0..nt {
            // Margins of −∞ (e.g. a soft AoA ≤ 0) rank lowest: map them to a finite floor.
            let y: Vec<f64> = evals
                .iter()
                .map(|e| e.outcomes[k].margin.max(-1e9))
                .collect();
            print!(" {:>5.2}", spearman(&x, &y));
        }
        println!();
    }
    if all.is_empty() {
        println!("\nno set passes every trend");
    } else {
        let mut ranked = all.clone();
        ranked.sort_by(|a, b| {
            a.set
                .distance_from_centre()
                .total_cmp(&b.set.distance_from_centre())
        });
        println!("\npassing sets, closest to the range centres first:");
        for e in &ranked {
            println!(
                "  distance {:.3}: {:?}",
                e.set.distance_from_centre(),
                e.set.values
            );
        }
        println!("\nchosen (closest to the centres of the documented ranges):");
        print_evaluation(ranked[0]);
    }
    Ok(ExitCode::SUCCESS)
}

fn print_evaluation(e: &crate::engine::bogie::consistency::SetEvaluation) {
    use crate::engine::bogie::consistency::PARAMETERS;
    for (p, v) in PARAMETERS.iter().zip(e.set.values) {
        println!("  {:<27} {v:.6} {}", p.name, p.unit);
    }
    for o in &e.outcomes {
        println!(
            "  {:<24} {:<5} {:>10.3} margin {:>+8.3}  ({})",
            o.trend.label(),
            match o.pass {
                Some(true) => "pass",
                Some(false) => "FAIL",
                None => "no-cv",
            },
            o.metric,
            o.margin,
            o.trend.metric_label()
        );
    }
    for (name, v) in &e.diagnostics {
        println!("  [diagnostic] {name:<40} {v:.3}");
    }
    for (tag, err) in &e.failures {
        println!("  not converged: {tag}: {err}");
    }
    println!("  ({} Newton iterations)", e.iterations);
}
