//! `corrugation contact CASE.json` (issue 2) and `corrugation bench contact`.
//!
//! Parses one contact case (DESIGN.md §8; unknown fields rejected), runs the chosen solver
//! from `engine::contact`, prints one JSON result. SI units throughout.

use std::{path::PathBuf, process::ExitCode, time::Instant};

use anyhow::{Context, bail};
use serde::{Deserialize, Serialize};

use crate::engine::contact::fastsim::{self, FastsimOptions, TractionBound};
use crate::engine::contact::grid::Grid;
use crate::engine::contact::hertz::HertzContact;
use crate::engine::contact::normal::{Load, NormalSolver};
use crate::engine::contact::tangential::{
    RollingState, SpinOffset, TangentialOptions, TangentialSolution, TangentialSolver,
};
use crate::engine::contact::wear::{WearCoefficient, WearLaw, WearMap, archard_depth};
use crate::engine::contact::wheelset::{self, PitchRate, WheelLoad, WheelsetCase, WheelsetResult};
use crate::engine::contact::{Creepage, Friction, Material, polach};
use crate::engine::geometry::{ContactGeometry, LayoutParams};
use crate::engine::profile::{RailProfile, WheelProfile};

#[derive(Debug, clap::Args)]
pub struct ContactArgs {
    /// Contact case JSON (DESIGN.md §8).
    pub case: PathBuf,
}

#[derive(Debug, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
enum GeometryIn {
    Ellipse { a_m: f64, b_m: f64 },
    Curvatures { a1_per_m: f64, b1_per_m: f64 },
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MaterialIn {
    shear_modulus_pa: f64,
    poisson: f64,
}

#[derive(Debug, Deserialize, Clone, Copy)]
#[serde(deny_unknown_fields)]
struct CreepageIn {
    longitudinal: f64,
    lateral: f64,
    spin_per_m: f64,
}

impl From<CreepageIn> for Creepage {
    fn from(c: CreepageIn) -> Self {
        Creepage {
            longitudinal: c.longitudinal,
            lateral: c.lateral,
            spin_per_m: c.spin_per_m,
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum FrictionIn {
    Constant(f64),
    Polach(PolachFrictionIn),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PolachFrictionIn {
    mu_static: f64,
    a_ratio: f64,
    b_s_per_m: f64,
}

#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
enum SolverIn {
    Hertz,
    ExactSteady,
    Fastsim,
    Polach,
    Transient,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct GridIn {
    nx: usize,
    ny: usize,
    /// Half-extent of the grid over the Hertz semi-axes (default 1.1, CONTACT's SCALE).
    #[serde(default)]
    scale: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StepIn {
    creepage: CreepageIn,
    shift_m: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct WearIn {
    /// Constant Archard k, or absent when `map` is given.
    #[serde(default)]
    k: Option<f64>,
    /// "jendel-2002".
    #[serde(default)]
    map: Option<String>,
    hardness_pa: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CaseIn {
    geometry: GeometryIn,
    material: MaterialIn,
    #[serde(default)]
    normal_force_n: Option<f64>,
    #[serde(default)]
    approach_m: Option<f64>,
    #[serde(default)]
    creepage: Option<CreepageIn>,
    #[serde(default)]
    friction: Option<FrictionIn>,
    solver: SolverIn,
    #[serde(default)]
    grid: Option<GridIn>,
    /// Rolling speed [m/s]; slip velocities, falling friction and wear scale with it. When
    /// absent, 1 m/s is used and reported (slip velocities are then per unit speed).
    #[serde(default)]
    speed_m_s: Option<f64>,
    /// FASTSIM traction bound: "elliptic" (default) or "parabolic".
    #[serde(default)]
    bound: Option<String>,
    #[serde(default)]
    steps: Option<Vec<StepIn>>,
    #[serde(default)]
    wear: Option<WearIn>,
}

#[derive(Debug, Serialize, Default)]
struct ContactOut {
    solver: String,
    normal_force_n: f64,
    approach_m: f64,
    p_max_pa: f64,
    a_m: f64,
    b_m: f64,
    speed_m_s: f64,
    fx_n: Option<f64>,
    fy_n: Option<f64>,
    mz_nm: Option<f64>,
    slip_fraction: Option<f64>,
    frictional_power_w: Option<f64>,
    /// Worn volume per metre rolled [m³/m].
    worn_volume_per_m_m3_per_m: Option<f64>,
    /// Largest wear depth worn into the rail by one passage of this contact [m].
    wear_depth_per_passage_m: Option<f64>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    steps: Vec<StepOut>,
}

#[derive(Debug, Serialize)]
struct StepOut {
    fx_n: f64,
    fy_n: f64,
    mz_nm: f64,
    slip_fraction: f64,
    frictional_power_w: f64,
    /// Wear depth of this step summed over the grid times element area [m³].
    worn_volume_m3: Option<f64>,
}

fn friction_of(f: &Option<FrictionIn>) -> anyhow::Result<Friction> {
    let f = match f {
        None => bail!("`friction` is required for a tangential solver"),
        Some(FrictionIn::Constant(mu)) => Friction::Constant(*mu),
        Some(FrictionIn::Polach(p)) => Friction::PolachExponential {
            mu_static: p.mu_static,
            a_ratio: p.a_ratio,
            b_s_per_m: p.b_s_per_m,
        },
    };
    f.validate()?;
    Ok(f)
}

fn wear_law_of(w: &Option<WearIn>) -> anyhow::Result<Option<WearLaw>> {
    let Some(w) = w else { return Ok(None) };
    let coefficient = match (&w.k, w.map.as_deref()) {
        (Some(k), None) => WearCoefficient::Constant(*k),
        (None, Some("jendel-2002")) => WearCoefficient::Map(WearMap::jendel_2002()),
        (None, Some(other)) => bail!("wear.map = {other:?}: the known map is \"jendel-2002\""),
        _ => bail!("wear: give exactly one of `k` or `map`"),
    };
    let law = WearLaw {
        coefficient,
        hardness_pa: w.hardness_pa,
    };
    law.validate()?;
    Ok(Some(law))
}

/// Solves one case; the JSON result.
fn solve_case(case: &CaseIn) -> anyhow::Result<ContactOut> {
    let material = Material::new(case.material.shear_modulus_pa, case.material.poisson)?;
    let speed = case.speed_m_s.unwrap_or(1.0);
    // Hertz ellipse: from the load, or (approach given) from the spring.
    let hertz = match (&case.geometry, case.normal_force_n, case.approach_m) {
        (GeometryIn::Ellipse { a_m, b_m }, Some(f), None) => {
            HertzContact::from_semi_axes(*a_m, *b_m, f, &material)?
        }
        (GeometryIn::Curvatures { a1_per_m, b1_per_m }, Some(f), None) => {
            HertzContact::from_curvatures(*a1_per_m, *b1_per_m, f, &material)?
        }
        (GeometryIn::Curvatures { a1_per_m, b1_per_m }, None, Some(d)) => {
            crate::engine::contact::hertz::HertzSpring::new(*a1_per_m, *b1_per_m, &material)?
                .contact_at_approach(d)?
        }
        (GeometryIn::Ellipse { .. }, None, Some(_)) => {
            bail!(
                "approach_m needs geometry.kind = \"curvatures\" (an ellipse is defined by its load)"
            )
        }
        _ => bail!("give exactly one of `normal_force_n` or `approach_m`"),
    };
    let mut out = ContactOut {
        normal_force_n: hertz.normal_force_n,
        approach_m: hertz.approach_m,
        p_max_pa: hertz.p_max_pa,
        a_m: hertz.a_m,
        b_m: hertz.b_m,
        speed_m_s: speed,
        ..Default::default()
    };
    let creepage: Creepage = match case.creepage {
        Some(c) => c.into(),
        None if matches!(case.solver, SolverIn::Hertz | SolverIn::Transient) => Creepage::default(),
        None => bail!("`creepage` is required for solver {:?}", case.solver),
    };
    creepage.validate()?;
    let wear = wear_law_of(&case.wear)?;
    match case.solver {
        SolverIn::Hertz => {
            out.solver = "hertz".into();
        }
        SolverIn::Polach => {
            out.solver = "polach".into();
            let friction = friction_of(&case.friction)?;
            let f = polach::creep_forces(&hertz, &material, &creepage, &friction, speed)?;
            out.fx_n = Some(f.fx_n);
            out.fy_n = Some(f.fy_n);
            out.mz_nm = Some(f.mz_nm);
        }
        SolverIn::Fastsim => {
            out.solver = "fastsim".into();
            let friction = friction_of(&case.friction)?;
            let bound = match case.bound.as_deref() {
                None | Some("elliptic") => TractionBound::Elliptic,
                Some("parabolic") => TractionBound::Parabolic,
                Some(o) => bail!("bound = {o:?}: use \"elliptic\" or \"parabolic\""),
            };
            let (nx, ny) = case.grid.as_ref().map_or((40, 40), |g| (g.nx, g.ny));
            let opts = FastsimOptions { nx, ny, bound };
            let s = fastsim::solve(&hertz, &material, &creepage, &friction, speed, &opts)?;
            out.fx_n = Some(s.forces.fx_n);
            out.fy_n = Some(s.forces.fy_n);
            out.mz_nm = Some(s.forces.mz_nm);
            out.slip_fraction = Some(s.slip_fraction);
            let mut power = 0.0;
            let mut volume_per_m = 0.0;
            for k in 0..s.x_m.len() {
                let v = [s.slip[k][0] * speed, s.slip[k][1] * speed];
                let t = s.traction_pa[k];
                power += (t[0] * v[0] + t[1] * v[1]).abs() * s.area_m2[k];
                if let Some(law) = &wear {
                    let mut d = [0.0];
                    archard_depth(&[s.pressure_pa[k]], &[v], 1.0 / speed, law, &mut d)?;
                    volume_per_m += d[0] * s.area_m2[k];
                }
            }
            out.frictional_power_w = Some(power);
            if wear.is_some() {
                out.worn_volume_per_m_m3_per_m = Some(volume_per_m);
            }
        }
        SolverIn::ExactSteady | SolverIn::Transient => {
            let g = case
                .grid
                .as_ref()
                .context("`grid` {nx, ny} is required for the grid solvers")?;
            let scale = g.scale.unwrap_or(1.1);
            crate::engine::contact::check_scale(scale)?;
            let grid = Grid::centred(g.nx, g.ny, scale * hertz.a_m, scale * hertz.b_m)?;
            let gap = grid.quadratic_gap(hertz.a1_per_m, hertz.b1_per_m);
            let mut normal = NormalSolver::plan(&grid, &material)?;
            let load = match case.approach_m {
                Some(d) => Load::Approach(d),
                None => Load::Force(hertz.normal_force_n),
            };
            let n = normal.solve(&gap, load)?;
            out.normal_force_n = n.normal_force_n;
            out.approach_m = n.approach_m;
            out.p_max_pa = n.p_max_pa;
            let friction = friction_of(&case.friction)?;
            let mut tang = TangentialSolver::plan(&grid, &material)?;
            if case.solver == SolverIn::ExactSteady {
                out.solver = "exact-steady".into();
                let t = tang.steady(&n.pressure_pa, &creepage, &friction, speed)?;
                fill_tangential(&mut out, &t);
                if let Some(law) = &wear {
                    let (vol, depth) = steady_wear(&grid, &n.pressure_pa, &t, speed, law)?;
                    out.worn_volume_per_m_m3_per_m = Some(vol);
                    out.wear_depth_per_passage_m = Some(depth);
                }
            } else {
                out.solver = "transient".into();
                let steps = case
                    .steps
                    .as_ref()
                    .context("`steps` [{creepage, shift_m}] is required for solver transient")?;
                let mut state = RollingState::at_rest(&grid);
                let mut sol = TangentialSolution::default();
                let mut depth = vec![0.0; grid.len()];
                for st in steps {
                    let c: Creepage = st.creepage.into();
                    tang.step_into(
                        &n.pressure_pa,
                        &c,
                        &friction,
                        speed,
                        st.shift_m,
                        &mut state,
                        &mut sol,
                    )?;
                    let worn = match &wear {
                        Some(law) => {
                            archard_depth(
                                &n.pressure_pa,
                                &sol.slip_velocity_m_s,
                                st.shift_m / speed,
                                law,
                                &mut depth,
                            )?;
                            Some(depth.iter().sum::<f64>() * grid.element_area_m2())
                        }
                        None => None,
                    };
                    out.steps.push(StepOut {
                        fx_n: sol.forces.fx_n,
                        fy_n: sol.forces.fy_n,
                        mz_nm: sol.forces.mz_nm,
                        slip_fraction: sol.slip_fraction,
                        frictional_power_w: sol.frictional_power_w,
                        worn_volume_m3: worn,
                    });
                }
                fill_tangential(&mut out, &sol);
            }
        }
    }
    Ok(out)
}

fn fill_tangential(out: &mut ContactOut, t: &TangentialSolution) {
    out.fx_n = Some(t.forces.fx_n);
    out.fy_n = Some(t.forces.fy_n);
    out.mz_nm = Some(t.forces.mz_nm);
    out.slip_fraction = Some(t.slip_fraction);
    out.frictional_power_w = Some(t.frictional_power_w);
}

/// Steady wear: volume per metre rolled, and the depth a rail point collects while the
/// contact passes over it (Σ over its grid row of k p |ṡ| dx / (V H)), maximised across y.
fn steady_wear(
    grid: &Grid,
    pressure: &[f64],
    t: &TangentialSolution,
    speed: f64,
    law: &WearLaw,
) -> anyhow::Result<(f64, f64)> {
    let mut depth = vec![0.0; grid.len()];
    archard_depth(
        pressure,
        &t.slip_velocity_m_s,
        grid.dx_m / speed,
        law,
        &mut depth,
    )?;
    let volume_per_m = depth.iter().sum::<f64>() * grid.dy_m;
    let mut best: f64 = 0.0;
    for j in 0..grid.ny {
        let row: f64 = depth[j * grid.nx..(j + 1) * grid.nx].iter().sum();
        best = best.max(row);
    }
    Ok((volume_per_m, best))
}

pub fn run(args: ContactArgs) -> anyhow::Result<ExitCode> {
    let text = std::fs::read_to_string(&args.case)
        .with_context(|| format!("reading {}", args.case.display()))?;
    let value: serde_json::Value = serde_json::from_str(&text)
        .with_context(|| format!("parsing {} (DESIGN.md §8)", args.case.display()))?;
    if value.get("wheelset").is_some() {
        let case: WheelsetFileIn = serde_json::from_value(value)
            .with_context(|| format!("parsing the wheelset case {}", args.case.display()))?;
        let dir = args.case.parent().map(PathBuf::from).unwrap_or_default();
        let out = run_wheelset(&case.wheelset, &dir)?;
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(ExitCode::SUCCESS);
    }
    let case: CaseIn = serde_json::from_str(&text)
        .with_context(|| format!("parsing {} (DESIGN.md §8)", args.case.display()))?;
    let out = solve_case(&case)?;
    println!("{}", serde_json::to_string_pretty(&out)?);
    Ok(ExitCode::SUCCESS)
}

type Timer<'t> =
    dyn Fn(&str, usize, Box<dyn FnMut() -> anyhow::Result<()> + '_>) -> anyhow::Result<f64> + 't;

/// The figures compared with CONTACT (40 × 40 elements across the ellipse, scale 1.1, one
/// thread): the normal solve at a = 6, b = 4 mm, and the exact steady solve at EPS 1e-5 on
/// three Hertz cases (fastsim.inp's spin + lateral case, tractcurv's ξ = 1.2e-3, and the
/// slender pure-spin oracle case A01, a/b = 4.65), cold and warm-started along a sweep.
fn bench_40x40(time: &Timer<'_>) -> anyhow::Result<()> {
    let m = Material::STEEL;
    let plan = |a: f64, b: f64| -> anyhow::Result<(Grid, NormalSolver, TangentialSolver)> {
        let grid = Grid::centred(44, 44, 1.1 * a, 1.1 * b)?;
        let normal = NormalSolver::plan(&grid, &m)?;
        let tang = TangentialSolver::plan(&grid, &m)?.with_options(TangentialOptions {
            tolerance: 1e-5,
            spin_offset: SpinOffset::Contact,
            ..TangentialOptions::default()
        })?;
        Ok((grid, normal, tang))
    };
    let h = HertzContact::from_semi_axes(6e-3, 4e-3, 50e3, &m)?;
    let (grid, mut normal, _) = plan(h.a_m, h.b_m)?;
    let gap = grid.quadratic_gap(h.a1_per_m, h.b1_per_m);
    let mut p = vec![0.0; grid.len()];
    time(
        "non-Hertzian normal 40x40, a = 6, b = 4 mm (cold)",
        400,
        Box::new(|| {
            normal.solve_into(&gap, Load::Force(h.normal_force_n), &mut p, false)?;
            Ok(())
        }),
    )?;
    let cases = [
        (
            "fastsim.inp a/b 2, eta + spin",
            8e-3,
            4e-3,
            82e3,
            0.3,
            [0.0, -6.25e-4, 0.625],
        ),
        (
            "tractcurv a/b 0.5, xi 1.2e-3",
            6.304e-3,
            12.61e-3,
            106.7e3,
            0.33,
            [1.2e-3, 0.0, 0.0],
        ),
        (
            "A01 a/b 4.65, pure spin",
            6.7079e-3,
            1.4424e-3,
            16937.0,
            0.42,
            [0.0, 0.0, 0.2742],
        ),
    ];
    for (label, a, b, n, mu, cr) in cases {
        let h = HertzContact::from_semi_axes(a, b, n, &m)?;
        let (grid, mut normal, mut tang) = plan(a, b)?;
        let ns = normal.solve(&grid.quadratic_gap(h.a1_per_m, h.b1_per_m), Load::Force(n))?;
        let c = Creepage {
            longitudinal: cr[0],
            lateral: cr[1],
            spin_per_m: cr[2],
        };
        let fr = Friction::Constant(mu);
        let sol = tang.steady(&ns.pressure_pa, &c, &fr, 30.0)?;
        time(
            &format!("exact steady 40x40 EPS 1e-5, {label}"),
            20,
            Box::new(|| {
                tang.steady(&ns.pressure_pa, &c, &fr, 30.0)?;
                Ok(())
            }),
        )?;
        // A sweep: creepages 1 % apart, each solve started from the last.
        let mut last = sol.traction_pa.clone();
        let mut k = 0usize;
        time(
            &format!("  warm-started along a 1 % creepage sweep"),
            20,
            Box::new(|| {
                k += 1;
                let f = 1.0 + 0.01 * (k % 10) as f64;
                let ck = Creepage {
                    longitudinal: c.longitudinal * f,
                    lateral: c.lateral * f,
                    spin_per_m: c.spin_per_m * f,
                };
                let s = tang.steady_from(&ns.pressure_pa, &ck, &fr, 30.0, Some(&last))?;
                last = s.traction_pa;
                Ok(())
            }),
        )?;
        println!(
            "{:<48} {:>10} FFT products, {} Newton rounds; Fx, Fy = {:+.4}, {:+.4} µFn",
            "  (cold solve)",
            sol.iterations,
            sol.friction_iterations,
            sol.forces.fx_n / (mu * n),
            sol.forces.fy_n / (mu * n)
        );
    }
    Ok(())
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct WheelsetFileIn {
    wheelset: WheelsetIn,
}

/// A wheelset on two rails (`engine::contact::wheelset`). Profile files are `.prw`/`.prr`
/// (SIMPACK) or `.csv` (mm), relative to the case file; "s1002" and "60e1" name the analytic
/// profiles.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct WheelsetIn {
    wheel_profile: String,
    /// Nominal rolling radius at the taping line [m].
    wheel_radius_m: f64,
    rail_profile: String,
    /// Cant the rail file carries, removed on reading [rad] (MBench_UIC60_v3.prr: −atan(1/40)).
    #[serde(default)]
    rail_file_cant_rad: f64,
    #[serde(default)]
    gauge_m: Option<f64>,
    #[serde(default)]
    rail_inclination_rad: Option<f64>,
    #[serde(default)]
    flange_back_spacing_m: Option<f64>,
    #[serde(default)]
    flange_back_to_taping_line_m: Option<f64>,
    lateral_m: f64,
    #[serde(default)]
    yaw_rad: f64,
    #[serde(default)]
    roll_rad: Option<f64>,
    /// Vertical load per wheel [N] (one value for both, or [left, right]).
    #[serde(default)]
    load_n: Option<LoadIn>,
    /// Or the vertical approach per wheel beyond first touch [m].
    #[serde(default)]
    approach_m: Option<LoadIn>,
    speed_m_s: f64,
    friction: f64,
    /// Ω [rad/s]; absent: free rolling (no net creep-force moment about the axle).
    #[serde(default)]
    pitch_rate_rad_s: Option<f64>,
    /// Element size of the patch grids [m] (default 0.2 mm).
    #[serde(default)]
    grid_step_m: Option<f64>,
    #[serde(default)]
    material: Option<MaterialIn>,
    /// Tangential tolerance relative to the solution (default 1e-6).
    #[serde(default)]
    tolerance: Option<f64>,
}

#[derive(Debug, Deserialize, Clone, Copy)]
#[serde(untagged)]
enum LoadIn {
    Both(f64),
    Each([f64; 2]),
}

impl LoadIn {
    fn each(self) -> [f64; 2] {
        match self {
            LoadIn::Both(v) => [v, v],
            LoadIn::Each(v) => v,
        }
    }
}

#[derive(Debug, Serialize)]
struct WheelsetOut {
    #[serde(flatten)]
    result: WheelsetResult,
    /// Wall time of the solve [s].
    time_s: f64,
}

fn read_profile_text(dir: &std::path::Path, name: &str) -> anyhow::Result<String> {
    let path = dir.join(name);
    std::fs::read_to_string(&path).with_context(|| format!("reading profile {}", path.display()))
}

/// Builds the track geometry of a wheelset case.
fn wheelset_geometry(w: &WheelsetIn, dir: &std::path::Path) -> anyhow::Result<ContactGeometry> {
    let lower = |s: &str| s.to_ascii_lowercase();
    let wheel = match lower(&w.wheel_profile).as_str() {
        "s1002" => WheelProfile::s1002().with_nominal_radius(w.wheel_radius_m)?,
        name if name.ends_with(".prw") => WheelProfile::from_prw_str(
            &w.wheel_profile,
            &read_profile_text(dir, &w.wheel_profile)?,
            w.wheel_radius_m,
        )?,
        name if name.ends_with(".csv") => WheelProfile::from_csv_str(
            &w.wheel_profile,
            &read_profile_text(dir, &w.wheel_profile)?,
            w.wheel_radius_m,
        )?,
        _ => bail!(
            "wheel_profile = {:?}: give \"s1002\" or a .prw / .csv file",
            w.wheel_profile
        ),
    };
    let rail = match lower(&w.rail_profile).as_str() {
        "60e1" | "uic60" => RailProfile::uic60_60e1(),
        name if name.ends_with(".prr") => RailProfile::from_prr_str(
            &w.rail_profile,
            &read_profile_text(dir, &w.rail_profile)?,
            w.rail_file_cant_rad,
            false,
        )?,
        name if name.ends_with(".csv") => {
            RailProfile::from_csv_str(&w.rail_profile, &read_profile_text(dir, &w.rail_profile)?)?
        }
        _ => bail!(
            "rail_profile = {:?}: give \"60e1\" or a .prr / .csv file",
            w.rail_profile
        ),
    };
    let d = LayoutParams::default();
    let layout = LayoutParams {
        gauge_m: w.gauge_m.unwrap_or(d.gauge_m),
        rail_inclination_rad: w.rail_inclination_rad.unwrap_or(d.rail_inclination_rad),
        flange_back_spacing_m: w.flange_back_spacing_m.unwrap_or(d.flange_back_spacing_m),
        flange_back_to_taping_line_m: w
            .flange_back_to_taping_line_m
            .unwrap_or(d.flange_back_to_taping_line_m),
    };
    Ok(ContactGeometry::new(wheel, rail, layout)?)
}

fn run_wheelset(w: &WheelsetIn, dir: &std::path::Path) -> anyhow::Result<WheelsetOut> {
    let geometry = wheelset_geometry(w, dir)?;
    let load = match (w.load_n, w.approach_m) {
        (Some(f), None) => f.each().map(WheelLoad::VerticalForce),
        (None, Some(d)) => d.each().map(WheelLoad::Approach),
        _ => bail!("wheelset: give exactly one of `load_n` or `approach_m`"),
    };
    let material = match &w.material {
        Some(m) => Material::new(m.shear_modulus_pa, m.poisson)?,
        None => Material::STEEL,
    };
    let case = WheelsetCase {
        lateral_m: w.lateral_m,
        yaw_rad: w.yaw_rad,
        roll_rad: w.roll_rad,
        load,
        speed_m_s: w.speed_m_s,
        mu: w.friction,
        pitch: w
            .pitch_rate_rad_s
            .map_or(PitchRate::FreeRolling, PitchRate::Prescribed),
        grid_step_m: w.grid_step_m.unwrap_or(0.2e-3),
        material,
        tolerance: w.tolerance.unwrap_or(1e-6),
    };
    let t0 = Instant::now();
    let result = wheelset::solve(&geometry, &case)?;
    Ok(WheelsetOut {
        result,
        time_s: t0.elapsed().as_secs_f64(),
    })
}

/// CPU time of this thread [s] from `/proc/thread-self/stat` (Linux; utime + stime in clock
/// ticks of 1/100 s, the kernel's USER_HZ), so that figures stay meaningful on a shared,
/// loaded machine. `None` elsewhere.
fn cpu_seconds() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/stat").ok()?;
    // Fields after the parenthesised command name: state is field 3, utime 14, stime 15.
    let rest = &text[text.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let utime: f64 = f.get(11)?.parse().ok()?;
    let stime: f64 = f.get(12)?.parse().ok()?;
    Some((utime + stime) / 100.0)
}

/// Per-solve timings (release build for the figures in the report). Single thread; CPU time
/// per solve is printed with the wall time beside it.
pub fn bench() -> anyhow::Result<ExitCode> {
    let m = Material::STEEL;
    let h = HertzContact::from_a1_and_ratio(0.8, 0.5, 106.7e3, &m)?;
    let c = Creepage {
        longitudinal: 1.2e-3,
        lateral: 0.0,
        spin_per_m: 0.0,
    };
    let mu = Friction::Constant(0.33);
    let time = |label: &str, reps: usize, mut f: Box<dyn FnMut() -> anyhow::Result<()> + '_>| {
        let (t0, c0) = (Instant::now(), cpu_seconds());
        for _ in 0..reps {
            f()?;
        }
        let wall = t0.elapsed().as_secs_f64() / reps as f64;
        let cpu = cpu_seconds()
            .zip(c0)
            .map(|(c1, c0)| (c1 - c0) / reps as f64);
        let per = cpu.unwrap_or(wall);
        println!(
            "{label:<48} {:>10.3} ms CPU per solve (wall {:.3} ms, {reps} runs)",
            per * 1e3,
            wall * 1e3
        );
        anyhow::Ok(per)
    };
    println!(
        "corrugation bench contact — tractcurv geometry (a = 6.3, b = 12.6 mm, N = 106.7 kN, ξ = 1.2e-3, µ = 0.33)"
    );
    let opts = FastsimOptions {
        nx: 40,
        ny: 40,
        bound: TractionBound::Parabolic,
    };
    time(
        "FASTSIM 40x40",
        2000,
        Box::new(|| {
            fastsim::solve(&h, &m, &c, &mu, 10.0, &opts)?;
            Ok(())
        }),
    )?;
    time(
        "Polach",
        100_000,
        Box::new(|| {
            polach::creep_forces(&h, &m, &c, &mu, 10.0)?;
            Ok(())
        }),
    )?;
    bench_40x40(&time)?;
    for (n, ny) in [(24usize, 16usize), (32, 32), (64, 64)] {
        let grid = Grid::centred(n, ny, 1.1 * h.a_m, 1.1 * h.b_m)?;
        let gap = grid.quadratic_gap(h.a1_per_m, h.b1_per_m);
        let t0 = Instant::now();
        let mut normal = NormalSolver::plan(&grid, &m)?;
        let mut tang = TangentialSolver::plan(&grid, &m)?;
        println!(
            "{:<48} {:>10.3} ms (once per grid)",
            format!("plan normal + tangential {n}x{ny}"),
            t0.elapsed().as_secs_f64() * 1e3
        );
        let mut p = vec![0.0; grid.len()];
        time(
            &format!("non-Hertzian normal {n}x{ny} (cold start)"),
            if n <= 32 { 200 } else { 40 },
            Box::new(|| {
                normal.solve_into(&gap, Load::Force(h.normal_force_n), &mut p, false)?;
                Ok(())
            }),
        )?;
        time(
            &format!("non-Hertzian normal {n}x{ny} (warm, same gap)"),
            if n <= 32 { 200 } else { 40 },
            Box::new(|| {
                normal.solve_into(&gap, Load::Force(h.normal_force_n), &mut p, true)?;
                Ok(())
            }),
        )?;
        // Slowly changing gap: a 5 µm, 40 mm roughness passing under the contact at 0.1 mm
        // per solve (the time-domain passage), each solve warm-started from the last.
        let mut k_r = 0usize;
        let mut rough = gap.clone();
        time(
            &format!("non-Hertzian normal {n}x{ny} (warm, rolling 0.1 mm)"),
            if n <= 32 { 200 } else { 40 },
            Box::new(|| {
                k_r += 1;
                let s = k_r as f64 * 1e-4;
                for j in 0..grid.ny {
                    for i in 0..grid.nx {
                        let x = grid.x(i) + s;
                        rough[j * grid.nx + i] = gap[j * grid.nx + i]
                            + 5e-6 * (2.0 * std::f64::consts::PI * x / 0.04).sin();
                    }
                }
                normal.solve_into(&rough, Load::Force(h.normal_force_n), &mut p, true)?;
                Ok(())
            }),
        )?;
        normal.solve_into(&gap, Load::Force(h.normal_force_n), &mut p, true)?;
        time(
            &format!("exact steady tangential {n}x{ny}"),
            2,
            Box::new(|| {
                tang.steady(&p, &c, &mu, 10.0)?;
                Ok(())
            }),
        )?;
        // Transient: roll from rest for 2 passes, then time steps in the rolling state.
        let mut state = RollingState::at_rest(&grid);
        let mut sol = TangentialSolution::default();
        for _ in 0..2 * n {
            tang.step_into(&p, &c, &mu, 10.0, grid.dx_m, &mut state, &mut sol)?;
        }
        let steps = if n <= 32 { 1000 } else { 200 };
        let mut k = 0usize;
        let per = time(
            &format!("transient step {n}x{ny} (sinusoidal creepage)"),
            steps,
            Box::new(|| {
                k += 1;
                let phase = k as f64 * 0.1;
                let ck = Creepage {
                    longitudinal: 1.2e-3 * (1.0 + 0.2 * phase.sin()),
                    ..c
                };
                tang.step_into(&p, &ck, &mu, 10.0, grid.dx_m, &mut state, &mut sol)?;
                Ok(())
            }),
        )?;
        println!(
            "{:<48} {:>10.1} s for 30 000 steps (3 m at 0.1 mm), last step {} iterations",
            format!("  => transient {n}x{ny}"),
            per * 30_000.0,
            sol.iterations
        );
    }
    Ok(ExitCode::SUCCESS)
}
