//! Wheel and rail cross-section profiles (issue 3).
//!
//! Owns the shapes: the S1002 wheel (EN 13715 piecewise definition), the 60E1 and BV50 rail
//! heads (tangent circular arcs), and profiles read from text (SIMPACK `.prw`/`.prr`, CSV).
//! Must not place profiles in the track (gauge, inclination, wheelset position belong to
//! [`crate::engine::geometry`]) and must not read files (callers pass the text).
//!
//! Conventions (SI, metres):
//! - Wheel: lateral coordinate `s_m` from the taping line, positive toward the **field side**
//!   (the flange is at s < 0, the flange back of S1002 at s = −0.070 m); the value is the
//!   radius increase F(s) over the nominal (taping-line) radius, so r(s) = r0 + F(s).
//! - Rail: lateral coordinate `t_m` from the head centreline, positive toward the **field
//!   side** (the gauge face is at t < 0); the value is the height h(t) ≤ 0 of the surface
//!   relative to the crown (upward positive), in the rail's own (un-inclined) axes.

// `!(x >= lo && x <= hi)` is used on purpose: it rejects NaN together with out-of-range values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod arcs;
pub mod file;
pub mod s1002;
pub mod spline;

use arcs::ArcHead;
use spline::CubicSpline;

/// Errors building or reading a profile.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProfileError {
    #[error("profile text, line {line}: {message}")]
    Parse { line: usize, message: String },
    #[error("profile has {found} points, at least {needed} are needed")]
    TooFewPoints { found: usize, needed: usize },
    #[error("profile lateral coordinate not strictly increasing at point {index}")]
    NotMonotonic { index: usize },
    #[error("profile contains a non-finite number")]
    NotFinite,
    #[error("invalid arc rail head: {0}")]
    InvalidArcHead(String),
    #[error("{field} = {value} outside the allowed range {range}")]
    OutOfRange {
        field: &'static str,
        value: f64,
        range: &'static str,
    },
    #[error("file is a {found} profile, expected a {expected} profile")]
    WrongKind {
        found: &'static str,
        expected: &'static str,
    },
}

/// Value, slope and second derivative of a profile function at one lateral coordinate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfilePoint {
    /// Function value (m).
    pub value_m: f64,
    /// First derivative (dimensionless).
    pub slope: f64,
    /// Second derivative (1/m).
    pub second_per_m: f64,
}

impl ProfilePoint {
    /// Signed curvature (1/m) of the graph of the function, κ = f''/(1+f'²)^{3/2}.
    pub fn curvature_per_m(&self) -> f64 {
        self.second_per_m / (1.0 + self.slope * self.slope).powf(1.5)
    }
}

/// How a profile function is defined.
#[derive(Debug, Clone, PartialEq)]
pub enum ProfileShape {
    /// The closed-form S1002 (wheel only).
    S1002,
    /// A symmetric arc rail head (depth below the crown).
    ArcHead(ArcHead),
    /// A natural cubic spline through sampled points.
    Spline(CubicSpline),
}

/// A wheel profile: F(s) over the taping-line radius.
#[derive(Debug, Clone, PartialEq)]
pub struct WheelProfile {
    pub name: String,
    pub shape: ProfileShape,
    /// Nominal rolling radius at the taping line (m).
    pub nominal_radius_m: f64,
    /// Lateral domain (m) used for contact search.
    pub domain_m: (f64, f64),
}

/// Allowed nominal wheel radius (m): light-rail to freight wheels.
const WHEEL_RADIUS_RANGE: (f64, f64) = (0.2, 0.7);

impl WheelProfile {
    /// S1002 (EN 13715, published-tables.md §2.6) at a nominal radius of 0.40 m: the C20-like
    /// preset wheel (825 mm new / 750 mm worn diameter, presets.md §7 "Wheel radius 0.40 m").
    /// The domain stops 1 mm short of the flange back, where the profile turns vertical.
    pub fn s1002() -> Self {
        Self {
            name: "S1002".into(),
            shape: ProfileShape::S1002,
            nominal_radius_m: 0.40,
            domain_m: (
                (s1002::S_FLANGE_BACK_MM + 1.0) * 1e-3,
                s1002::S_FIELD_END_MM * 1e-3,
            ),
        }
    }

    /// The same shape at another nominal radius, range 0.2–0.7 m.
    pub fn with_nominal_radius(mut self, radius_m: f64) -> Result<Self, ProfileError> {
        if !(radius_m >= WHEEL_RADIUS_RANGE.0 && radius_m <= WHEEL_RADIUS_RANGE.1) {
            return Err(ProfileError::OutOfRange {
                field: "nominal_radius_m",
                value: radius_m,
                range: "0.2..=0.7 m",
            });
        }
        self.nominal_radius_m = radius_m;
        Ok(self)
    }

    /// A wheel from sampled (s, F) points in metres (any order; sorted here).
    pub fn from_points(
        name: &str,
        mut points_m: Vec<(f64, f64)>,
        nominal_radius_m: f64,
    ) -> Result<Self, ProfileError> {
        points_m.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (t, y): (Vec<f64>, Vec<f64>) = points_m.into_iter().unzip();
        let spline = CubicSpline::new(t, y)?;
        let domain_m = spline.domain();
        Self {
            name: name.into(),
            shape: ProfileShape::Spline(spline),
            nominal_radius_m: 0.4,
            domain_m,
        }
        .with_nominal_radius(nominal_radius_m)
    }

    /// A wheel from a SIMPACK `.prw` text. The file's z is positive downward, i.e. a radius
    /// increase (so F = z); with `mirror.y = 1` the file's y is −s (this is how
    /// MBench_S1002_v3.prw relates to the S1002 definition, published-tables.md §2.6).
    /// The file's y = 0 must be the taping line and z = 0 the taping-line radius.
    pub fn from_prw_str(
        name: &str,
        text: &str,
        nominal_radius_m: f64,
    ) -> Result<Self, ProfileError> {
        let raw = file::parse_simpack(text)?;
        if raw.kind == Some(0) {
            return Err(ProfileError::WrongKind {
                found: "rail",
                expected: "wheel",
            });
        }
        let sign = if raw.mirror_y { -1.0 } else { 1.0 };
        let pts = raw.points_m.iter().map(|&(y, z)| (sign * y, z)).collect();
        Self::from_points(name, pts, nominal_radius_m)
    }

    /// A wheel from CSV text: columns s (mm, from the taping line, positive toward the field
    /// side) and F (mm, radius increase over the taping line).
    pub fn from_csv_str(
        name: &str,
        text: &str,
        nominal_radius_m: f64,
    ) -> Result<Self, ProfileError> {
        let raw = file::parse_csv_mm(text)?;
        Self::from_points(name, raw.points_m, nominal_radius_m)
    }

    /// F(s), F'(s), F''(s) at `s_m` (clamped into the domain).
    pub fn eval(&self, s_m: f64) -> ProfilePoint {
        let s = s_m.clamp(self.domain_m.0, self.domain_m.1);
        let (v, d, dd) = match &self.shape {
            ProfileShape::S1002 => {
                let (f, d1, d2) = s1002::eval_mm(s * 1e3);
                (f * 1e-3, d1, d2 * 1e3)
            }
            ProfileShape::Spline(sp) => sp.eval(s),
            ProfileShape::ArcHead(h) => {
                let (z, dz, d2z) = h.eval_depth(s);
                (-z, -dz, -d2z)
            }
        };
        ProfilePoint {
            value_m: v,
            slope: d,
            second_per_m: dd,
        }
    }

    /// Rolling radius r0 + F(s) (m).
    pub fn radius_m(&self, s_m: f64) -> f64 {
        self.nominal_radius_m + self.eval(s_m).value_m
    }
}

/// A rail head profile: height h(t) ≤ 0 below the crown, in the rail's own axes.
#[derive(Debug, Clone, PartialEq)]
pub struct RailProfile {
    pub name: String,
    pub shape: ProfileShape,
    /// Lateral domain (m) used for contact search.
    pub domain_m: (f64, f64),
}

/// 60E1 / UIC60 head: R300 to 10.50 mm, R80, R13, 1:20 flank tangent at 36.00 mm from the
/// centreline (published-tables.md §2.6, fitted to MBench_UIC60_v3.prr below 1e-3 mm).
const UIC60_T1_M: f64 = 10.50e-3;
const UIC60_HALF_WIDTH_M: f64 = 36.00e-3;
/// Contact never reaches deeper than the S1002 flange height (28 mm) plus margin; 35 mm keeps
/// the 1:20 flank straight (the benchmark file's flank is straight to about 33 mm, below
/// which the head-to-web fillet starts).
const RAIL_MAX_DEPTH_M: f64 = 35.0e-3;

impl RailProfile {
    /// 60E1 (UIC60) rail head, see the constants above for the source.
    pub fn uic60_60e1() -> Self {
        Self::from_arc_head(
            "60E1",
            ArcHead::build(
                [300e-3, 80e-3, 13e-3],
                UIC60_T1_M,
                UIC60_HALF_WIDTH_M,
                1.0 / 20.0,
                RAIL_MAX_DEPTH_M,
            ),
        )
    }

    /// BV50 (Swedish 50 kg/m, probably 50E3) rail head. Head radii 13/80/300 mm are given
    /// (DESIGN.md §3.1, issue 3); the rest is **assumed** (presets.md §3 marks it unknown):
    /// the 60E1/54E1 arrangement — crown R300 to 10.5 mm, then R80, then R13 ending tangent to
    /// a 1:20 flank — with a 70 mm head width (presets.md §3: BV50 head 70–72 mm; the verified
    /// neighbour 54E1 has 70 mm). So BV50 differs from 60E1 only by a 1 mm narrower half-head.
    pub fn bv50() -> Self {
        Self::from_arc_head(
            "BV50",
            ArcHead::build(
                [300e-3, 80e-3, 13e-3],
                UIC60_T1_M,
                35.0e-3,
                1.0 / 20.0,
                RAIL_MAX_DEPTH_M,
            ),
        )
    }

    fn from_arc_head(name: &str, head: Result<ArcHead, ProfileError>) -> Self {
        match head {
            Ok(h) => {
                let e = h.half_extent_m();
                Self {
                    name: name.into(),
                    shape: ProfileShape::ArcHead(h),
                    domain_m: (-e, e),
                }
            }
            // The built-in heads use fixed, valid constants (checked by the unit tests); an
            // error here would be a programming error, reported as an empty-domain profile.
            Err(_) => Self {
                name: format!("{name} (invalid)"),
                shape: ProfileShape::S1002,
                domain_m: (0.0, 0.0),
            },
        }
    }

    /// A rail from sampled (t, depth-below-crown) points in metres, t positive toward the
    /// field side (any order; sorted here).
    pub fn from_points(name: &str, mut points_m: Vec<(f64, f64)>) -> Result<Self, ProfileError> {
        points_m.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (t, z): (Vec<f64>, Vec<f64>) = points_m.into_iter().unzip();
        let h = z.into_iter().map(|v| -v).collect();
        let spline = CubicSpline::new(t, h)?;
        let domain_m = spline.domain();
        Ok(Self {
            name: name.into(),
            shape: ProfileShape::Spline(spline),
            domain_m,
        })
    }

    /// A rail from a SIMPACK `.prr` text (z positive downward). The points are first rotated
    /// by `uncant_rad` (positive turns the field side down: y' = y cos a + z sin a,
    /// z' = −y sin a + z cos a) to remove a cant already built into the file, then shifted so
    /// the highest point is at t = 0, depth 0, and mirrored if `gauge_side_positive_y` (we use
    /// t positive toward the field side). Only the single-valued run of points on both sides
    /// of the crown is kept (the file may continue past a vertical tangent).
    ///
    /// MBench_UIC60_v3.prr ("already canted") has its gauge side at negative y and is canted
    /// 1:40: use `uncant_rad = −atan(1/40)`, `gauge_side_positive_y = false`.
    pub fn from_prr_str(
        name: &str,
        text: &str,
        uncant_rad: f64,
        gauge_side_positive_y: bool,
    ) -> Result<Self, ProfileError> {
        let raw = file::parse_simpack(text)?;
        if raw.kind == Some(1) {
            return Err(ProfileError::WrongKind {
                found: "wheel",
                expected: "rail",
            });
        }
        if !(uncant_rad.abs() <= 0.2) {
            return Err(ProfileError::OutOfRange {
                field: "uncant_rad",
                value: uncant_rad,
                range: "-0.2..=0.2 rad",
            });
        }
        let (sa, ca) = uncant_rad.sin_cos();
        let mirror = if raw.mirror_y { -1.0 } else { 1.0 };
        let rotated: Vec<(f64, f64)> = raw
            .points_m
            .iter()
            .map(|&(y, z)| {
                let y = mirror * y;
                (y * ca + z * sa, -y * sa + z * ca)
            })
            .collect();
        let pts = single_valued_run(&rotated)?;
        let top_z = pts.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        let centre_t = head_centre_t(&pts, top_z + HEAD_CENTRE_DEPTH_M).unwrap_or_else(|| {
            pts.iter()
                .copied()
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map_or(0.0, |p| p.0)
        });
        let side = if gauge_side_positive_y { -1.0 } else { 1.0 };
        let shifted = pts
            .iter()
            .map(|&(t, z)| (side * (t - centre_t), z - top_z))
            .collect();
        Self::from_points(name, shifted)
    }

    /// A rail from CSV text: columns t (mm from the head centreline, positive toward the field
    /// side) and depth below the crown (mm, positive downward).
    pub fn from_csv_str(name: &str, text: &str) -> Result<Self, ProfileError> {
        let raw = file::parse_csv_mm(text)?;
        Self::from_points(name, raw.points_m)
    }

    /// h(t), h'(t), h''(t) at `t_m` (clamped into the domain).
    pub fn eval(&self, t_m: f64) -> ProfilePoint {
        let t = t_m.clamp(self.domain_m.0, self.domain_m.1);
        let (v, d, dd) = match &self.shape {
            ProfileShape::ArcHead(h) => {
                let (z, dz, d2z) = h.eval_depth(t);
                (-z, -dz, -d2z)
            }
            ProfileShape::Spline(sp) => sp.eval(t),
            ProfileShape::S1002 => (0.0, 0.0, 0.0),
        };
        ProfilePoint {
            value_m: v,
            slope: d,
            second_per_m: dd,
        }
    }
}

/// Depth below the crown (m) at which a file rail's head centre is taken as the midpoint of
/// its two sides: 14 mm, the gauge-measuring depth (EN 13848-1), where the sides are steep so
/// the midpoint is well defined (the crown is too flat to locate it to better than ~0.2 mm).
const HEAD_CENTRE_DEPTH_M: f64 = 14.0e-3;

/// Midpoint of the two lateral positions where the polyline (increasing t) crosses depth `z`.
fn head_centre_t(pts: &[(f64, f64)], z: f64) -> Option<f64> {
    let mut crossings = pts.windows(2).filter_map(|w| {
        let (a, b) = (w[0], w[1]);
        ((a.1 - z) * (b.1 - z) <= 0.0 && a.1 != b.1)
            .then(|| a.0 + (z - a.1) / (b.1 - a.1) * (b.0 - a.0))
    });
    let first = crossings.next()?;
    let last = crossings.next_back()?;
    Some(0.5 * (first + last))
}

/// The longest run of points around the highest one (minimum z, z downward) in which the
/// lateral coordinate keeps one direction, returned in increasing lateral order.
fn single_valued_run(pts: &[(f64, f64)]) -> Result<Vec<(f64, f64)>, ProfileError> {
    if pts.len() < 4 {
        return Err(ProfileError::TooFewPoints {
            found: pts.len(),
            needed: 4,
        });
    }
    let top = pts
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.1.total_cmp(&b.1.1))
        .map(|(i, _)| i)
        .unwrap_or(0);
    let dir = if top + 1 < pts.len() {
        (pts[top + 1].0 - pts[top].0).signum()
    } else {
        (pts[top].0 - pts[top - 1].0).signum()
    };
    let mut lo = top;
    while lo > 0 && (pts[lo].0 - pts[lo - 1].0) * dir > 0.0 {
        lo -= 1;
    }
    let mut hi = top;
    while hi + 1 < pts.len() && (pts[hi + 1].0 - pts[hi].0) * dir > 0.0 {
        hi += 1;
    }
    let mut run = pts[lo..=hi].to_vec();
    if dir < 0.0 {
        run.reverse();
    }
    Ok(run)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// published-tables.md §2.6 S1002 check values [C], tolerance 1e-5 mm (5 printed decimals).
    #[test]
    fn s1002_check_values() {
        let checks = [
            (-70.0, 9.51926),
            (-60.0, 26.90871),
            (-55.0, 28.00000),
            (-40.0, 16.29070),
            (-30.0, 3.92157),
            (-10.0, 0.52276),
            (0.0, 0.0),
            (10.0, -0.20840),
            (30.0, -0.64623),
            (60.0, -2.63568),
        ];
        for (s, f) in checks {
            let (v, _, _) = s1002::eval_mm(s);
            assert!(
                (v - f).abs() < 1e-5,
                "S1002 F({s}) = {v:.6} mm, published {f} (published-tables.md §2.6, tol 1e-5 mm)"
            );
        }
    }

    /// Slopes and curvatures are the derivatives of the value (central differences,
    /// tolerance 1e-6 relative to the size of the quantity) for wheel and rails.
    #[test]
    fn derivatives_match_finite_differences() {
        let w = WheelProfile::s1002();
        let rails = [RailProfile::uic60_60e1(), RailProfile::bv50()];
        let h = 1e-7;
        type Case = (String, Box<dyn Fn(f64) -> ProfilePoint>, f64);
        let mut cases: Vec<Case> = Vec::new();
        for s_mm in [
            -65.0, -52.0, -45.0, -39.0, -36.0, -30.0, -10.0, 5.0, 31.0, 40.0,
        ] {
            let w = w.clone();
            cases.push((
                format!("S1002 s={s_mm}"),
                Box::new(move |x| w.eval(x)),
                s_mm * 1e-3,
            ));
        }
        for r in rails {
            for t_mm in [-34.0, -30.0, -20.0, -5.0, 5.0, 20.0, 30.0] {
                let r = r.clone();
                let name = format!("{} t={t_mm}", r.name);
                cases.push((name, Box::new(move |x| r.eval(x)), t_mm * 1e-3));
            }
        }
        for (name, f, x) in cases {
            let p = f(x);
            let d_fd = (f(x + h).value_m - f(x - h).value_m) / (2.0 * h);
            let dd_fd = (f(x + h).slope - f(x - h).slope) / (2.0 * h);
            assert!(
                (p.slope - d_fd).abs() < 1e-6 * (1.0 + p.slope.abs()),
                "{name}: slope {} vs FD {d_fd}",
                p.slope
            );
            assert!(
                (p.second_per_m - dd_fd).abs() < 1e-4 * (1.0 + p.second_per_m.abs()),
                "{name}: second {} vs FD {dd_fd}",
                p.second_per_m
            );
        }
    }

    /// 60E1 arc centres against published-tables.md §2.6 ("60E1 head arcs"): R80 centre
    /// (7.700, 80.135), R13 centre (23.016, 14.909), transitions 10.50 / 25.99 mm, flank
    /// tangent depth 14.26 mm; tolerance 1e-3 mm (the table prints 3 decimals).
    #[test]
    fn uic60_arcs_match_table() {
        let ProfileShape::ArcHead(h) = RailProfile::uic60_60e1().shape else {
            panic!("60E1 must be an arc head");
        };
        let mm = |v: f64| v * 1e3;
        let close = |a: f64, b: f64, tol: f64| (a - b).abs() < tol;
        assert!(
            close(mm(h.centres_m[1].0), 7.700, 1e-3),
            "R80 centre t {}",
            mm(h.centres_m[1].0)
        );
        assert!(
            close(mm(h.centres_m[1].1), 80.135, 1e-3),
            "R80 centre z {}",
            mm(h.centres_m[1].1)
        );
        assert!(
            close(mm(h.centres_m[2].0), 23.016, 1e-3),
            "R13 centre t {}",
            mm(h.centres_m[2].0)
        );
        assert!(
            close(mm(h.centres_m[2].1), 14.909, 1e-3),
            "R13 centre z {}",
            mm(h.centres_m[2].1)
        );
        assert!(
            close(mm(h.ends_m[1]), 25.99, 5e-3),
            "R80/R13 at {}",
            mm(h.ends_m[1])
        );
        assert!(
            close(mm(h.flank_start_depth_m), 14.26, 5e-3),
            "flank at {}",
            mm(h.flank_start_depth_m)
        );
    }

    #[test]
    fn bad_inputs_are_typed_errors() {
        assert!(matches!(
            WheelProfile::s1002().with_nominal_radius(f64::NAN),
            Err(ProfileError::OutOfRange {
                field: "nominal_radius_m",
                ..
            })
        ));
        assert!(matches!(
            WheelProfile::from_csv_str("x", "s,F\n1,2\n", 0.4),
            Err(ProfileError::TooFewPoints { .. })
        ));
        assert!(matches!(
            WheelProfile::from_csv_str("x", "1,0\n2,0\n2,1\n3,1\n", 0.4),
            Err(ProfileError::NotMonotonic { .. })
        ));
        assert!(matches!(
            file::parse_csv_mm("1,0\n2,0\nfoo,1\n3,1\n"),
            Err(ProfileError::Parse { line: 3, .. })
        ));
    }
}
