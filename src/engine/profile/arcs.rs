//! Rail heads built from tangent circular arcs and a straight flank (60E1, BV50).
//!
//! Owns the construction of a symmetric R_crown–R_mid–R_corner head with a 1:n flank, and its
//! evaluation; must not place the rail in the track (inclination and gauge are geometry's).
//!
//! Coordinates: t (m) lateral from the head centreline, depth z_down (m) below the crown.
//! Each arc k has its centre below the surface; a surface point at angle ω from the vertical
//! is (c_t + R sin ω, c_z − R cos ω), so dz_down/dt = tan ω, and consecutive arcs are tangent
//! where their centres lie on the common normal (published-tables.md §2.6, "60E1 head arcs").

use super::ProfileError;

/// A symmetric rail head: crown arc, middle arc, corner arc and straight flank.
#[derive(Debug, Clone, PartialEq)]
pub struct ArcHead {
    /// Radii (m) of crown, middle and corner arcs.
    pub radii_m: [f64; 3],
    /// Arc centres (t, z_down) in m, for the t ≥ 0 half.
    pub centres_m: [(f64, f64); 3],
    /// Lateral end (m) of each arc for the t ≥ 0 half (the last one is the flank tangent point).
    pub ends_m: [f64; 3],
    /// Depth of the flank tangent point (m).
    pub flank_start_depth_m: f64,
    /// Flank inclination dt/dz_down (1/20 for a 1:20 flank).
    pub flank_dt_dz: f64,
    /// Deepest point kept (m below the crown); the profile stops there.
    pub max_depth_m: f64,
}

impl ArcHead {
    /// Build the head from its radii, the crown/middle transition `t1_m`, the head half-width
    /// at the flank tangent point `half_width_m`, and the flank inclination.
    ///
    /// The middle/corner transition angle is found by bisection so that the corner arc ends,
    /// tangent to the flank, at `half_width_m`.
    pub fn build(
        radii_m: [f64; 3],
        t1_m: f64,
        half_width_m: f64,
        flank_dt_dz: f64,
        max_depth_m: f64,
    ) -> Result<Self, ProfileError> {
        let [r0, r1, r2] = radii_m;
        if !(r0 > r1 && r1 > r2 && r2 > 0.0 && t1_m > 0.0 && t1_m < r0) {
            return Err(ProfileError::InvalidArcHead(
                "need R_crown > R_mid > R_corner > 0 and 0 < t1 < R_crown".into(),
            ));
        }
        if !(flank_dt_dz > 0.0 && flank_dt_dz < 1.0) {
            return Err(ProfileError::InvalidArcHead(format!(
                "flank inclination dt/dz {flank_dt_dz} outside (0, 1)"
            )));
        }
        let c0 = (0.0, r0);
        let w1 = (t1_m / r0).asin();
        let p1 = (r0 * w1.sin(), r0 - r0 * w1.cos());
        let c1 = (p1.0 - r1 * w1.sin(), p1.1 + r1 * w1.cos());
        // Flank tangent angle: dz/dt = 1/flank_dt_dz.
        let w3 = (1.0 / flank_dt_dz).atan();
        let end_t = |w2: f64| {
            let c2 = (c1.0 + (r1 - r2) * w2.sin(), c1.1 - (r1 - r2) * w2.cos());
            (c2, c2.0 + r2 * w3.sin())
        };
        let (mut lo, mut hi) = (w1, w3);
        if !(end_t(lo).1 <= half_width_m && end_t(hi).1 >= half_width_m) {
            return Err(ProfileError::InvalidArcHead(format!(
                "half width {half_width_m} m not reachable with these radii"
            )));
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if end_t(mid).1 < half_width_m {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let w2 = 0.5 * (lo + hi);
        let (c2, t3) = end_t(w2);
        let t2 = c1.0 + r1 * w2.sin();
        let z3 = c2.1 - r2 * w3.cos();
        if max_depth_m <= z3 {
            return Err(ProfileError::InvalidArcHead(
                "max depth must lie below the flank tangent point".into(),
            ));
        }
        Ok(Self {
            radii_m,
            centres_m: [c0, c1, c2],
            ends_m: [t1_m, t2, t3],
            flank_start_depth_m: z3,
            flank_dt_dz,
            max_depth_m,
        })
    }

    /// Half-width (m) at the deepest kept point; the profile domain is ±this.
    pub fn half_extent_m(&self) -> f64 {
        self.ends_m[2] + (self.max_depth_m - self.flank_start_depth_m) * self.flank_dt_dz
    }

    /// Depth below the crown z_down (m), dz/dt and d²z/dt² (1/m) at lateral `t_m`.
    pub fn eval_depth(&self, t_m: f64) -> (f64, f64, f64) {
        let sign = if t_m < 0.0 { -1.0 } else { 1.0 };
        let u = t_m.abs().min(self.half_extent_m());
        let (z, dz, d2z) = if u > self.ends_m[2] {
            (
                self.flank_start_depth_m + (u - self.ends_m[2]) / self.flank_dt_dz,
                1.0 / self.flank_dt_dz,
                0.0,
            )
        } else {
            let k = if u <= self.ends_m[0] {
                0
            } else if u <= self.ends_m[1] {
                1
            } else {
                2
            };
            let (ct, cz) = self.centres_m[k];
            let r = self.radii_m[k];
            let du = u - ct;
            let w = (r * r - du * du).max(0.0).sqrt();
            (cz - w, du / w, r * r / (w * w * w))
        };
        (z, sign * dz, d2z)
    }
}
