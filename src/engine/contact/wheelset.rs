//! Wheelset-on-rail contact: the patches of both wheels of a wheelset in a given pose on a
//! track, each solved non-Hertzian on a grid (normal and exact steady tangential), with the
//! creepages from the wheelset's kinematics.
//!
//! Owns the per-wheel load search, the patch grids and the rigid-slip kinematics. Contact
//! points, curvatures and undeformed gaps come from [`crate::engine::geometry`]; the solvers
//! from this module's siblings. Must not: do IO or read clocks.
//!
//! Method (the CONTACT module 1 / Manchester benchmark case):
//! 1. roll and height from the rigid contact (both wheels touch; a prescribed roll replaces
//!    the solved one, the height then follows from the lower wheel);
//! 2. each wheel is pressed in by its own vertical approach δ beyond touching, found by a
//!    secant search on `Σ_k F_n,k n_z,k = F_z` (or δ prescribed); every local minimum of the
//!    separation that overlaps at that approach is a patch (one or two per wheel), with the
//!    effective approach of `ContactGeometry::contacts_with_approach`;
//! 3. per patch a grid of `step × step` elements in the contact tangent plane (x along the
//!    track, s along `e_t = (0, n_z, −n_y)`, centred at the contact point and sized to the
//!    rigid interpenetration region), the undeformed gap from `gap_function`, the normal
//!    problem at that approach;
//! 4. creepages from the rigid-body velocity of the wheel material at the contact point:
//!    the axle centre moves at V along the track and the wheelset turns at Ω about its axle
//!    `e_a`, so `v = V x̂ + Ω e_a × (c − o)`, `ξ = v·x̂/V`, `η = v·e_t/V`, `φ = Ω (e_a·n)/V`
//!    (rolling-radius difference, yaw and contact angle all enter through c and e_a). The
//!    frame (x̂, e_t, n) is right-handed with n from the rail into the wheel: CONTACT's
//!    convention for body 1 = wheel. Ω is prescribed or iterated (secant) until the creep
//!    forces have no net moment about the axle;
//! 5. the exact steady tangential problem per patch (Coulomb friction).
//!
//! Simplifications, stated: each wheel is pressed in along the track vertical by its own δ
//! at the rigid pose's roll (the extra roll of unequal approaches, below 0.1 mrad, is not fed
//! back to the contact positions); the vertical balance counts the normal forces only; patches
//! of one wheel are solved separately (their grids do not overlap when they are apart, as
//! tread and flange are).

use super::grid::Grid;
use super::normal::{Load, NormalOptions, NormalSolver};
use super::tangential::{ElementState, TangentialOptions, TangentialSolver};
use super::{ContactError, Creepage, Friction, Material, check_range};
use crate::engine::geometry::{ContactGeometry, ContactPoint, GeometryError, Side, WheelsetPose};

/// Load of one wheel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WheelLoad {
    /// Vertical force on the wheel [N], (0, 1e6].
    VerticalForce(f64),
    /// Vertical approach beyond first touch [m], (0, 1e-3].
    Approach(f64),
}

/// Rotation speed of the wheelset about its axle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PitchRate {
    /// Ω [rad/s], (0, 2000].
    Prescribed(f64),
    /// Ω such that the creep forces have no net moment about the axle (free rolling).
    FreeRolling,
}

/// One wheelset-on-rail case (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelsetCase {
    /// Lateral shift of the wheelset [m], [−0.03, 0.03].
    pub lateral_m: f64,
    /// Yaw [rad], [−0.05, 0.05].
    pub yaw_rad: f64,
    /// Roll [rad], [−0.05, 0.05]; `None`: from the rigid contact (both wheels touch).
    pub roll_rad: Option<f64>,
    /// Loads of the left and right wheel.
    pub load: [WheelLoad; 2],
    /// Forward speed [m/s].
    pub speed_m_s: f64,
    /// Coulomb friction coefficient, (0, 2].
    pub mu: f64,
    /// Pitch rate.
    pub pitch: PitchRate,
    /// Element size of the patch grids [m], [2e-5, 2e-3] (the benchmark's 0.2 mm).
    pub grid_step_m: f64,
    /// Elastic constants.
    pub material: Material,
    /// Tangential solver tolerance (relative to the solution), [1e-10, 1e-2].
    pub tolerance: f64,
}

/// Errors of the wheelset case.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WheelsetError {
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    #[error(transparent)]
    Contact(#[from] ContactError),
    /// The contact point reaches the end of a profile: beyond flange contact.
    #[error(
        "lateral shift {lateral_m} m is beyond flange contact on the {side:?} wheel: the contact point reaches the end of the {profile} profile (wheel s = {wheel_s_m} m)"
    )]
    BeyondFlange {
        side: Side,
        lateral_m: f64,
        profile: &'static str,
        wheel_s_m: f64,
    },
    /// A patch needs more than the grid's element cap at this element size.
    #[error(
        "patch on the {side:?} wheel needs {elements} elements per side at step {step_m} m (at most 512): use a coarser grid_step_m"
    )]
    PatchTooLarge {
        side: Side,
        elements: usize,
        step_m: f64,
    },
    /// The load search did not converge.
    #[error(
        "vertical load search on the {side:?} wheel did not converge (force {force_n} N of {target_n} N)"
    )]
    LoadNotConverged {
        side: Side,
        force_n: f64,
        target_n: f64,
    },
}

/// Result of one contact patch, in the patch frame (x along the track, s along the rail
/// profile tangent e_t, n into the wheel); forces act on the wheel.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PatchResult {
    pub side: Side,
    /// Contact point (geometry): wheel and rail profile coordinates, track-frame points,
    /// contact angle, rolling radius.
    pub wheel_s_m: f64,
    pub rail_t_m: f64,
    pub rail_point_m: [f64; 3],
    pub wheel_point_m: [f64; 3],
    pub contact_angle_rad: f64,
    pub rolling_radius_m: f64,
    /// Approach along the normal used for this patch [m].
    pub approach_m: f64,
    pub normal_force_n: f64,
    /// Creep forces on the wheel: along x and along e_t [N]; spin moment about n through
    /// the contact point [N·m].
    pub fx_n: f64,
    pub fs_n: f64,
    pub mz_nm: f64,
    pub p_max_pa: f64,
    /// Centre of pressure relative to the contact point, (x, s) [m].
    pub pressure_centre_m: [f64; 2],
    pub contact_area_m2: f64,
    /// Creepages (ξ, η, φ [1/m]).
    pub creepage: [f64; 3],
    pub slip_fraction: f64,
    /// Grid: nx, ny, dx, dy [m], lower corner (x0, s0) [m].
    pub grid: [f64; 6],
    /// Element states, one string per row s (lowest s first), one character per x
    /// (trailing edge first): '.' exterior, 'A' adhesion, 'S' slip.
    pub map: Vec<String>,
}

/// Result of the wheelset case.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct WheelsetResult {
    /// Pose of the rigid contact (roll, height with both wheels touching).
    pub pose: WheelsetPose,
    /// Vertical approach of each wheel beyond touching (left, right) [m].
    pub wheel_approach_m: [f64; 2],
    /// Vertical force of each wheel from the normal forces (left, right) [N].
    pub wheel_vertical_force_n: [f64; 2],
    /// Ω [rad/s] and Ω r0 / V − 1.
    pub pitch_rate_rad_s: f64,
    pub pitch_rate_relative: f64,
    /// Net moment of the creep forces about the axle [N·m].
    pub axle_moment_nm: f64,
    pub patches: Vec<PatchResult>,
    /// Tangential FFT products over all solves.
    pub tangential_products: usize,
}

/// A patch after the normal solve.
struct Patch {
    contact: ContactPoint,
    /// Pose with this wheel pressed in.
    pose: WheelsetPose,
    approach_m: f64,
    grid: Grid,
    pressure_pa: Vec<f64>,
    normal_force_n: f64,
    p_max_pa: f64,
    solver: Option<Box<TangentialSolver>>,
    traction: Option<Vec<[f64; 2]>>,
}

impl WheelsetCase {
    fn validate(&self) -> Result<(), ContactError> {
        check_range("wheelset.lateral_m", self.lateral_m, -0.03, 0.03)?;
        check_range("wheelset.yaw_rad", self.yaw_rad, -0.05, 0.05)?;
        if let Some(r) = self.roll_rad {
            check_range("wheelset.roll_rad", r, -0.05, 0.05)?;
        }
        for l in self.load {
            match l {
                WheelLoad::VerticalForce(f) => check_range("wheelset.load_n", f, 1e-3, 1e6)?,
                WheelLoad::Approach(d) => check_range("wheelset.approach_m", d, 1e-9, 1e-3)?,
            }
        }
        check_range("wheelset.speed_m_s", self.speed_m_s, 1e-3, 200.0)?;
        check_range("wheelset.mu", self.mu, 1e-6, 2.0)?;
        if let PitchRate::Prescribed(w) = self.pitch {
            check_range("wheelset.pitch_rate_rad_s", w, 1e-6, 2000.0)?;
        }
        check_range("wheelset.grid_step_m", self.grid_step_m, 2e-5, 2e-3)?;
        check_range("wheelset.tolerance", self.tolerance, 1e-10, 1e-2)?;
        self.material.validate()
    }
}

/// Solves the wheelset case on `geometry` (profiles, gauge, inclination, flange-back
/// spacing already placed).
pub fn solve(
    geometry: &ContactGeometry,
    case: &WheelsetCase,
) -> Result<WheelsetResult, WheelsetError> {
    case.validate()?;
    let mut pose = geometry.rigid_contact(case.lateral_m, case.yaw_rad)?.pose;
    if let Some(roll) = case.roll_rad {
        pose.roll_rad = roll;
        // Height: the lower wheel touches.
        let g = [Side::Left, Side::Right]
            .iter()
            .map(|&s| geometry.contacts(&pose, s).map(|c| c[0].gap_m))
            .collect::<Result<Vec<_>, _>>()?;
        pose.vertical_m -= g[0].min(g[1]) / geometry.layout.rail_inclination_rad.cos();
    }
    let mut patches = Vec::new();
    let mut approach = [0.0; 2];
    let mut vertical = [0.0; 2];
    for (k, side) in [Side::Left, Side::Right].into_iter().enumerate() {
        let (d, f, p) = press_wheel(geometry, &pose, side, case)?;
        approach[k] = d;
        vertical[k] = f;
        patches.extend(p);
    }
    let r0 = geometry.wheel.nominal_radius_m;
    let v = case.speed_m_s;
    let mut products = 0usize;
    let (omega, moment, results) = match case.pitch {
        PitchRate::Prescribed(w) => {
            let (m, r) = tangential(&mut patches, case, w, &mut products)?;
            (w, m, r)
        }
        PitchRate::FreeRolling => free_rolling(geometry, &mut patches, case, &mut products)?,
    };
    Ok(WheelsetResult {
        pose,
        wheel_approach_m: approach,
        wheel_vertical_force_n: vertical,
        pitch_rate_rad_s: omega,
        pitch_rate_relative: omega * r0 / v - 1.0,
        axle_moment_nm: moment,
        patches: results,
        tangential_products: products,
    })
}

/// Secant search of Ω for zero net creep-force moment about the axle, from Ω = V/r̄ (r̄ the
/// load-weighted rolling radius); to 1e-7 of µ F_z r0, at most 12 solves.
fn free_rolling(
    geometry: &ContactGeometry,
    patches: &mut [Patch],
    case: &WheelsetCase,
    products: &mut usize,
) -> Result<(f64, f64, Vec<PatchResult>), WheelsetError> {
    let fsum: f64 = patches.iter().map(|p| p.normal_force_n).sum();
    let rbar: f64 = patches
        .iter()
        .map(|p| p.normal_force_n * p.contact.rolling_radius_m)
        .sum::<f64>()
        / fsum;
    let tol = 1e-7 * case.mu * fsum * geometry.wheel.nominal_radius_m;
    let wa0 = case.speed_m_s / rbar;
    let (ma0, ra0) = tangential(patches, case, wa0, products)?;
    if ma0.abs() < tol {
        return Ok((wa0, ma0, ra0));
    }
    let (mut wa, mut ma) = (wa0, ma0);
    let mut wb = wa0 * (1.0 + 1e-5);
    let (mut mb, mut rb) = tangential(patches, case, wb, products)?;
    for _ in 0..12 {
        if mb.abs() < tol || mb == ma {
            break;
        }
        let next = wb - mb * (wb - wa) / (mb - ma);
        (wa, ma) = (wb, mb);
        wb = next;
        (mb, rb) = tangential(patches, case, wb, products)?;
    }
    Ok((wb, mb, rb))
}

/// Axle direction e_a of a pose (the wheelset frame of `ContactGeometry`: yaw ψ about z, then
/// roll φ about the forward axis).
fn axle(pose: &WheelsetPose) -> [f64; 3] {
    let (sp, cp) = pose.yaw_rad.sin_cos();
    let (sr, cr) = pose.roll_rad.sin_cos();
    [-sp * cr, cp * cr, sr]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot3(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Presses one wheel in: returns (vertical approach, vertical force, patches).
fn press_wheel(
    geometry: &ContactGeometry,
    pose: &WheelsetPose,
    side: Side,
    case: &WheelsetCase,
) -> Result<(f64, f64, Vec<Patch>), WheelsetError> {
    let cb = geometry.layout.rail_inclination_rad.cos();
    let first = geometry.contacts(pose, side)?[0];
    let touch = first.gap_m / cb;
    let at = |d: f64| -> Result<(f64, Vec<Patch>), WheelsetError> {
        let pz = WheelsetPose {
            vertical_m: pose.vertical_m - touch - d,
            ..*pose
        };
        let mut patches = Vec::new();
        let mut fz = 0.0;
        for (c, a) in geometry.contacts_with_approach(&pz, side)? {
            if a <= 0.0 {
                continue;
            }
            check_ends(geometry, &c, case)?;
            let p = build_patch(geometry, &pz, c, a, case)?;
            fz += p.normal_force_n * c.normal[2];
            patches.push(p);
        }
        Ok((fz, patches))
    };
    let target = match case.load[if side == Side::Left { 0 } else { 1 }] {
        WheelLoad::Approach(d) => {
            let (f, p) = at(d)?;
            return Ok((d, f, p));
        }
        WheelLoad::VerticalForce(f) => f,
    };
    // Start: the Hertz approach of the first point (along its normal, then vertical).
    let nz = first.normal[2].max(0.1);
    let (a1, b1) = (first.hertz_a_per_m(), first.hertz_b_per_m());
    let mut d0 = if a1 > 0.0 && b1 > 0.0 {
        super::hertz::HertzSpring::new(a1, b1, &case.material)?.approach_m(target / nz) / nz
    } else {
        20e-6
    };
    // Secant on F^(2/3), nearly linear in the approach (Hertz: F ∝ δ^1.5).
    let g = |f: f64| f.max(0.0).powf(2.0 / 3.0) - target.powf(2.0 / 3.0);
    let (mut f0, mut p0) = at(d0)?;
    let mut d1 = d0 * 1.05;
    for _ in 0..30 {
        if (f0 / target - 1.0).abs() < 1e-6 {
            return Ok((d0, f0, p0));
        }
        let (f1, p1) = at(d1)?;
        let (g0, g1) = (g(f0), g(f1));
        let next = if g1 != g0 {
            d1 - g1 * (d1 - d0) / (g1 - g0)
        } else {
            d1 * 1.1
        };
        (d0, f0, p0) = (d1, f1, p1);
        d1 = next.clamp(0.25 * d0, 4.0 * d0).min(1e-3);
    }
    Err(WheelsetError::LoadNotConverged {
        side,
        force_n: f0,
        target_n: target,
    })
}

/// A contact point at the end of a profile means the flange has been climbed past.
fn check_ends(
    geometry: &ContactGeometry,
    c: &ContactPoint,
    case: &WheelsetCase,
) -> Result<(), WheelsetError> {
    let (s0, s1) = geometry.wheel.domain_m;
    let (t0, t1) = geometry.rail.domain_m;
    let wheel_end = c.wheel_s_m - s0 < 0.5e-3 || s1 - c.wheel_s_m < 0.5e-3;
    let rail_end = c.rail_t_m - t0 < 0.5e-3 || t1 - c.rail_t_m < 0.5e-3;
    if wheel_end || rail_end {
        return Err(WheelsetError::BeyondFlange {
            side: c.side,
            lateral_m: case.lateral_m,
            profile: if wheel_end { "wheel" } else { "rail" },
            wheel_s_m: c.wheel_s_m,
        });
    }
    Ok(())
}

/// Grid, undeformed gap and normal solution of one patch at approach `approach_m` (along the
/// normal). The grid covers the rigid interpenetration region plus three elements and is
/// widened (×1.5, at most three times) while pressure reaches its border.
fn build_patch(
    geometry: &ContactGeometry,
    pose: &WheelsetPose,
    contact: ContactPoint,
    approach_m: f64,
    case: &WheelsetCase,
) -> Result<Patch, WheelsetError> {
    let step = case.grid_step_m;
    let h = |x: f64, s: f64| {
        geometry
            .gap_function(pose, &contact, x, s)
            .map(|g| g - contact.normal_gap_m)
    };
    // Extent of the interpenetration region along ±x and ±s.
    let reach = |dir: [f64; 2]| {
        let mut r = 0.0;
        while r < 0.06 {
            let r_next = r + step;
            match h(dir[0] * r_next, dir[1] * r_next) {
                Some(v) if v < approach_m => r = r_next,
                _ => break,
            }
        }
        r
    };
    let ex = reach([1.0, 0.0]).max(reach([-1.0, 0.0]));
    let es = reach([0.0, 1.0]).max(reach([0.0, -1.0]));
    let mut half = [ex + 3.0 * step, es + 3.0 * step];
    let normal_options = NormalOptions {
        tolerance: 1e-9,
        ..NormalOptions::default()
    };
    for _attempt in 0..4 {
        let nx = (2.0 * half[0] / step).ceil() as usize;
        let ny = (2.0 * half[1] / step).ceil() as usize;
        let elements = nx.max(ny);
        if elements > super::grid::MAX_ELEMENTS_PER_SIDE {
            return Err(WheelsetError::PatchTooLarge {
                side: contact.side,
                elements,
                step_m: step,
            });
        }
        let grid = Grid::new(
            nx,
            ny,
            step,
            step,
            -0.5 * nx as f64 * step,
            -0.5 * ny as f64 * step,
        )?;
        // Off either profile the bodies are apart: a gap far beyond any approach.
        let gap = grid.sample(|x, s| h(x, s).unwrap_or(1e-2));
        let mut solver = NormalSolver::plan(&grid, &case.material)?.with_options(normal_options)?;
        let ns = solver.solve(&gap, Load::Approach(approach_m))?;
        let on_border = (0..grid.len()).any(|k| {
            let (i, j) = (k % nx, k / nx);
            ns.pressure_pa[k] > 0.0 && (i == 0 || j == 0 || i == nx - 1 || j == ny - 1)
        });
        if !on_border {
            return Ok(Patch {
                contact,
                pose: *pose,
                approach_m,
                grid,
                normal_force_n: ns.normal_force_n,
                p_max_pa: ns.p_max_pa,
                pressure_pa: ns.pressure_pa,
                solver: None,
                traction: None,
            });
        }
        half = [1.5 * half[0], 1.5 * half[1]];
    }
    Err(ContactError::NoContact {
        reason: "the patch's pressure reaches the border of its grid after widening it three times",
    }
    .into())
}

/// Creepages of a patch from the kinematics at pitch rate `omega` (module doc, step 4).
fn creepage_of(patch: &Patch, speed_m_s: f64, omega: f64) -> Creepage {
    let ea = axle(&patch.pose);
    let c = patch.contact.wheel_point_m;
    let o = [0.0, patch.pose.lateral_m, patch.pose.vertical_m];
    let arm = [c[0] - o[0], c[1] - o[1], c[2] - o[2]];
    let w = cross(ea, arm);
    let v = [speed_m_s + omega * w[0], omega * w[1], omega * w[2]];
    let n = patch.contact.normal;
    let et = [0.0, n[2], -n[1]];
    Creepage {
        longitudinal: v[0] / speed_m_s,
        lateral: dot3(v, et) / speed_m_s,
        spin_per_m: omega * dot3(ea, n) / speed_m_s,
    }
}

/// Exact steady tangential solves of all patches at pitch rate `omega`, each warm-started
/// from its previous solution; returns the net creep-force moment about the axle and the
/// per-patch results.
fn tangential(
    patches: &mut [Patch],
    case: &WheelsetCase,
    omega: f64,
    products: &mut usize,
) -> Result<(f64, Vec<PatchResult>), WheelsetError> {
    let mut moment = 0.0;
    let mut out = Vec::with_capacity(patches.len());
    for patch in patches.iter_mut() {
        let creep = creepage_of(patch, case.speed_m_s, omega);
        let mut solver = match patch.solver.take() {
            Some(s) => s,
            None => Box::new(
                TangentialSolver::plan(&patch.grid, &case.material)?.with_options(
                    TangentialOptions {
                        tolerance: case.tolerance,
                        ..TangentialOptions::default()
                    },
                )?,
            ),
        };
        let sol = solver.steady_from(
            &patch.pressure_pa,
            &creep,
            &Friction::Constant(case.mu),
            case.speed_m_s,
            patch.traction.as_deref(),
        );
        patch.solver = Some(solver);
        let sol = sol?;
        *products += sol.iterations;
        let n = patch.contact.normal;
        let et = [0.0, n[2], -n[1]];
        let force = [
            sol.forces.fx_n,
            sol.forces.fy_n * et[1],
            sol.forces.fy_n * et[2],
        ];
        let c = patch.contact.wheel_point_m;
        let arm = [
            c[0],
            c[1] - patch.pose.lateral_m,
            c[2] - patch.pose.vertical_m,
        ];
        moment += dot3(cross(arm, force), axle(&patch.pose));
        out.push(patch_result(patch, &creep, &sol));
        patch.traction = Some(sol.traction_pa);
    }
    Ok((moment, out))
}

fn patch_result(
    patch: &Patch,
    creep: &Creepage,
    sol: &super::tangential::TangentialSolution,
) -> PatchResult {
    let g = &patch.grid;
    let area = g.element_area_m2();
    let (mut cx, mut cs, mut a_c) = (0.0, 0.0, 0.0);
    for j in 0..g.ny {
        for i in 0..g.nx {
            let p = patch.pressure_pa[j * g.nx + i];
            cx += p * g.x(i);
            cs += p * g.y(j);
            if p > 0.0 {
                a_c += area;
            }
        }
    }
    let psum: f64 = patch.pressure_pa.iter().sum();
    let map = (0..g.ny)
        .map(|j| {
            (0..g.nx)
                .map(|i| match sol.state[j * g.nx + i] {
                    ElementState::Exterior => '.',
                    ElementState::Stick => 'A',
                    ElementState::Slip => 'S',
                })
                .collect()
        })
        .collect();
    let c = &patch.contact;
    PatchResult {
        side: c.side,
        wheel_s_m: c.wheel_s_m,
        rail_t_m: c.rail_t_m,
        rail_point_m: c.rail_point_m,
        wheel_point_m: c.wheel_point_m,
        contact_angle_rad: c.contact_angle_rad,
        rolling_radius_m: c.rolling_radius_m,
        approach_m: patch.approach_m,
        normal_force_n: patch.normal_force_n,
        fx_n: sol.forces.fx_n,
        fs_n: sol.forces.fy_n,
        mz_nm: sol.forces.mz_nm,
        p_max_pa: patch.p_max_pa,
        pressure_centre_m: [cx / psum, cs / psum],
        contact_area_m2: a_c,
        creepage: [creep.longitudinal, creep.lateral, creep.spin_per_m],
        slip_fraction: sol.slip_fraction,
        grid: [g.nx as f64, g.ny as f64, g.dx_m, g.dy_m, g.x0_m, g.y0_m],
        map,
    }
}
