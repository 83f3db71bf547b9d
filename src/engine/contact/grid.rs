//! The potential contact area: a uniform grid of rectangular elements, x along rolling.
//!
//! Owns grid geometry and validation. Must not: do IO or panic on user sizes.

use super::{ContactError, check_range};

/// Largest number of elements per side accepted (the FFT works on 2n × 2n).
pub const MAX_ELEMENTS_PER_SIDE: usize = 512;
/// Smallest number of elements per side accepted (1: a 2-D strip, as CONTACT with MY = 1).
pub const MIN_ELEMENTS_PER_SIDE: usize = 1;

/// Uniform grid of `nx × ny` elements of size `dx × dy`; element (i, j) has centre
/// `(x0 + (i+½)dx, y0 + (j+½)dy)` and index `j*nx + i` (x fastest).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    pub nx: usize,
    pub ny: usize,
    pub dx_m: f64,
    pub dy_m: f64,
    /// Lower x edge of the grid [m].
    pub x0_m: f64,
    /// Lower y edge of the grid [m].
    pub y0_m: f64,
}

impl Grid {
    /// A validated grid: `nx, ny ∈ [1, 512]`, `dx, dy ∈ [1e-8, 1] m`.
    pub fn new(
        nx: usize,
        ny: usize,
        dx_m: f64,
        dy_m: f64,
        x0_m: f64,
        y0_m: f64,
    ) -> Result<Grid, ContactError> {
        for (field, v) in [("grid.nx", nx), ("grid.ny", ny)] {
            if !(MIN_ELEMENTS_PER_SIDE..=MAX_ELEMENTS_PER_SIDE).contains(&v) {
                return Err(ContactError::GridSize {
                    field,
                    value: v,
                    min: MIN_ELEMENTS_PER_SIDE,
                    max: MAX_ELEMENTS_PER_SIDE,
                });
            }
        }
        check_range("grid.dx_m", dx_m, 1e-8, 1.0)?;
        check_range("grid.dy_m", dy_m, 1e-8, 1.0)?;
        check_range("grid.x0_m", x0_m, -10.0, 10.0)?;
        check_range("grid.y0_m", y0_m, -10.0, 10.0)?;
        Ok(Grid {
            nx,
            ny,
            dx_m,
            dy_m,
            x0_m,
            y0_m,
        })
    }

    /// Grid centred on the origin covering `[−half_x, half_x] × [−half_y, half_y]`.
    pub fn centred(
        nx: usize,
        ny: usize,
        half_x_m: f64,
        half_y_m: f64,
    ) -> Result<Grid, ContactError> {
        check_range("grid.half_x_m", half_x_m, 1e-8, 1.0)?;
        check_range("grid.half_y_m", half_y_m, 1e-8, 1.0)?;
        Grid::new(
            nx,
            ny,
            2.0 * half_x_m / nx as f64,
            2.0 * half_y_m / ny as f64,
            -half_x_m,
            -half_y_m,
        )
    }

    /// Number of elements.
    pub fn len(&self) -> usize {
        self.nx * self.ny
    }

    /// Always false (a grid has at least one element).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Element area [m²].
    pub fn element_area_m2(&self) -> f64 {
        self.dx_m * self.dy_m
    }

    /// Centre x of column i [m].
    pub fn x(&self, i: usize) -> f64 {
        self.x0_m + (i as f64 + 0.5) * self.dx_m
    }

    /// Centre y of row j [m].
    pub fn y(&self, j: usize) -> f64 {
        self.y0_m + (j as f64 + 0.5) * self.dy_m
    }

    /// Samples `f(x, y)` at every element centre (index `j*nx + i`).
    pub fn sample(&self, mut f: impl FnMut(f64, f64) -> f64) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.len());
        for j in 0..self.ny {
            for i in 0..self.nx {
                out.push(f(self.x(i), self.y(j)));
            }
        }
        out
    }

    /// Undeformed gap of an ellipsoidal (Hertzian) pair, `h = A x² + B y²` [m].
    pub fn quadratic_gap(&self, a1_per_m: f64, b1_per_m: f64) -> Vec<f64> {
        self.sample(|x, y| a1_per_m * x * x + b1_per_m * y * y)
    }

    /// Undeformed gap from two surfaces sampled at element centres: `h = z_wheel − z_rail`,
    /// both heights measured along the common normal pointing from the rail into the wheel.
    /// Callers add roughness and profile changes to either surface before calling; a constant
    /// offset does not matter under force control.
    pub fn gap_from_surfaces(
        &self,
        wheel_z_m: &[f64],
        rail_z_m: &[f64],
    ) -> Result<Vec<f64>, ContactError> {
        for (field, s) in [("wheel_z_m", wheel_z_m), ("rail_z_m", rail_z_m)] {
            if s.len() != self.len() {
                return Err(ContactError::LengthMismatch {
                    field,
                    len: s.len(),
                    expected: self.len(),
                });
            }
        }
        let mut h = Vec::with_capacity(self.len());
        for (w, r) in wheel_z_m.iter().zip(rail_z_m) {
            let v = w - r;
            if !v.is_finite() {
                return Err(ContactError::NotFinite {
                    field: "gap",
                    value: v,
                });
            }
            h.push(v);
        }
        Ok(h)
    }
}
