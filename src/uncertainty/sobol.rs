//! Sobol' low-discrepancy points (Sobol' 1967) with Joe–Kuo direction numbers, optionally
//! scrambled (Matoušek's random linear matrix scramble plus a random digital shift, seeded
//! ChaCha8), and a seeded Latin hypercube (McKay, Beckman & Conover 1979).
//!
//! The scramble keeps the net property of the sequence (each of the first 2^m points lies in
//! its own dyadic interval of width 2^-m per coordinate) and makes the points an unbiased
//! random sample of the cube, so replicated scrambles give honest error bars.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Bits of every coordinate (2^32 points at most).
const BITS: usize = 32;

/// Largest dimension with direction numbers here.
pub const MAX_DIMENSIONS: usize = 64;

/// Joe & Kuo, "Constructing Sobol sequences with better two-dimensional projections", SIAM J.
/// Sci. Comput. 30 (2008) 2635–2654; their file new-joe-kuo-6.21201, the lines of dimensions
/// 2–64 as `(s, a, [m_1 … m_s])` (dimension 1 is the van der Corput sequence and needs none).
/// Copyright (c) 2008, Frances Y. Kuo and Stephen Joe, all rights reserved; redistributed
/// under their BSD-style licence (https://web.maths.unsw.edu.au/~fkuo/sobol/), which asks
/// that this notice be kept.
const JOE_KUO: [(u32, u32, &[u32]); MAX_DIMENSIONS - 1] = [
    (1, 0, &[1]),
    (2, 1, &[1, 3]),
    (3, 1, &[1, 3, 1]),
    (3, 2, &[1, 1, 1]),
    (4, 1, &[1, 1, 3, 3]),
    (4, 4, &[1, 3, 5, 13]),
    (5, 2, &[1, 1, 5, 5, 17]),
    (5, 4, &[1, 1, 5, 5, 5]),
    (5, 7, &[1, 1, 7, 11, 19]),
    (5, 11, &[1, 1, 5, 1, 1]),
    (5, 13, &[1, 1, 1, 3, 11]),
    (5, 14, &[1, 3, 5, 5, 31]),
    (6, 1, &[1, 3, 3, 9, 7, 49]),
    (6, 13, &[1, 1, 1, 15, 21, 21]),
    (6, 16, &[1, 3, 1, 13, 27, 49]),
    (6, 19, &[1, 1, 1, 15, 7, 5]),
    (6, 22, &[1, 3, 1, 15, 13, 25]),
    (6, 25, &[1, 1, 5, 5, 19, 61]),
    (7, 1, &[1, 3, 7, 11, 23, 15, 103]),
    (7, 4, &[1, 3, 7, 13, 13, 15, 69]),
    (7, 7, &[1, 1, 3, 13, 7, 35, 63]),
    (7, 8, &[1, 3, 5, 9, 1, 25, 53]),
    (7, 14, &[1, 3, 1, 13, 9, 35, 107]),
    (7, 19, &[1, 3, 1, 5, 27, 61, 31]),
    (7, 21, &[1, 1, 5, 11, 19, 41, 61]),
    (7, 28, &[1, 3, 5, 3, 3, 13, 69]),
    (7, 31, &[1, 1, 7, 13, 1, 19, 1]),
    (7, 32, &[1, 3, 7, 5, 13, 19, 59]),
    (7, 37, &[1, 1, 3, 9, 25, 29, 41]),
    (7, 41, &[1, 3, 5, 13, 23, 1, 55]),
    (7, 42, &[1, 3, 7, 3, 13, 59, 17]),
    (7, 50, &[1, 3, 1, 3, 5, 53, 69]),
    (7, 55, &[1, 1, 5, 5, 23, 33, 13]),
    (7, 56, &[1, 1, 7, 7, 1, 61, 123]),
    (7, 59, &[1, 1, 7, 9, 13, 61, 49]),
    (7, 62, &[1, 3, 3, 5, 3, 55, 33]),
    (8, 14, &[1, 3, 1, 15, 31, 13, 49, 245]),
    (8, 21, &[1, 3, 5, 15, 31, 59, 63, 97]),
    (8, 22, &[1, 3, 1, 11, 11, 11, 77, 249]),
    (8, 38, &[1, 3, 1, 11, 27, 43, 71, 9]),
    (8, 47, &[1, 1, 7, 15, 21, 11, 81, 45]),
    (8, 49, &[1, 3, 7, 3, 25, 31, 65, 79]),
    (8, 50, &[1, 3, 1, 1, 19, 11, 3, 205]),
    (8, 52, &[1, 1, 5, 9, 19, 21, 29, 157]),
    (8, 56, &[1, 3, 7, 11, 1, 33, 89, 185]),
    (8, 67, &[1, 3, 3, 3, 15, 9, 79, 71]),
    (8, 70, &[1, 3, 7, 11, 15, 39, 119, 27]),
    (8, 84, &[1, 1, 3, 1, 11, 31, 97, 225]),
    (8, 97, &[1, 1, 1, 3, 23, 43, 57, 177]),
    (8, 103, &[1, 3, 7, 7, 17, 17, 37, 71]),
    (8, 115, &[1, 3, 1, 5, 27, 63, 123, 213]),
    (8, 122, &[1, 1, 3, 5, 11, 43, 53, 133]),
    (9, 8, &[1, 3, 5, 5, 29, 17, 47, 173, 479]),
    (9, 13, &[1, 3, 3, 11, 3, 1, 109, 9, 69]),
    (9, 16, &[1, 1, 1, 5, 17, 39, 23, 5, 343]),
    (9, 22, &[1, 3, 1, 5, 25, 15, 31, 103, 499]),
    (9, 25, &[1, 1, 1, 11, 11, 17, 63, 105, 183]),
    (9, 44, &[1, 1, 5, 11, 9, 29, 97, 231, 363]),
    (9, 47, &[1, 1, 5, 15, 19, 45, 41, 7, 383]),
    (9, 52, &[1, 3, 7, 7, 31, 19, 83, 137, 221]),
    (9, 55, &[1, 1, 1, 3, 23, 15, 111, 223, 83]),
    (9, 59, &[1, 1, 5, 13, 31, 15, 55, 25, 161]),
    (9, 62, &[1, 1, 3, 13, 25, 47, 39, 87, 257]),
];

/// Bad sampling request.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SamplingError {
    #[error("{field} = {value} outside the allowed range {allowed}")]
    OutOfRange {
        field: &'static str,
        value: usize,
        allowed: String,
    },
}

fn check(field: &'static str, value: usize, low: usize, high: usize) -> Result<(), SamplingError> {
    if (low..=high).contains(&value) {
        Ok(())
    } else {
        Err(SamplingError::OutOfRange {
            field,
            value,
            allowed: format!("{low}..={high}"),
        })
    }
}

/// Direction numbers v_1 … v_32 of dimension `d` (0-based), each a 32-bit column of the
/// generator matrix with its first row as the top bit (Bratley & Fox 1988 recurrence).
fn directions(d: usize) -> [u32; BITS] {
    let mut v = [0u32; BITS];
    if d == 0 {
        for (j, vj) in v.iter_mut().enumerate() {
            *vj = 1 << (BITS - 1 - j);
        }
        return v;
    }
    let (s, a, m) = JOE_KUO[d - 1];
    let s = s as usize;
    for j in 0..s {
        v[j] = m[j] << (BITS - 1 - j);
    }
    for j in s..BITS {
        let mut x = v[j - s] ^ (v[j - s] >> s);
        for k in 1..s {
            if (a >> (s - 1 - k)) & 1 == 1 {
                x ^= v[j - k];
            }
        }
        v[j] = x;
    }
    v
}

/// A Sobol' sequence in `dims` dimensions, scrambled or not.
#[derive(Debug, Clone)]
pub struct Sobol {
    columns: Vec<[u32; BITS]>,
    shifts: Vec<u32>,
}

impl Sobol {
    /// The plain (unscrambled) sequence: point 0 is the origin.
    pub fn new(dims: usize) -> Result<Self, SamplingError> {
        check("dimensions", dims, 1, MAX_DIMENSIONS)?;
        Ok(Self {
            columns: (0..dims).map(directions).collect(),
            shifts: vec![0; dims],
        })
    }

    /// The sequence under a random linear matrix scramble and digital shift drawn from
    /// `seed` (a lower-triangular GF(2) matrix with unit diagonal per dimension multiplies
    /// every direction number, then a random 32-bit word is XORed onto every point).
    pub fn scrambled(dims: usize, seed: u64) -> Result<Self, SamplingError> {
        let mut s = Self::new(dims)?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        for (cols, shift) in s.columns.iter_mut().zip(s.shifts.iter_mut()) {
            // Row p (output bit p, counted from the top) sums input bits 0..=p.
            let rows: Vec<u32> = (0..BITS)
                .map(|p| {
                    let below = if p == 0 { 0 } else { !(u32::MAX >> p) };
                    (rng.random::<u32>() & below) | (1 << (BITS - 1 - p))
                })
                .collect();
            for c in cols.iter_mut() {
                let mut out = 0u32;
                for (p, row) in rows.iter().enumerate() {
                    if (row & *c).count_ones() & 1 == 1 {
                        out |= 1 << (BITS - 1 - p);
                    }
                }
                *c = out;
            }
            *shift = rng.random::<u32>();
        }
        Ok(s)
    }

    pub fn dims(&self) -> usize {
        self.columns.len()
    }

    /// Point `index` (Gray-code order, as Antonov & Saleev 1979), each coordinate in
    /// (0, 1): the 32-bit integer plus half a unit of its last bit, over 2^32, so that no
    /// coordinate is exactly 0 or 1 (inverse distribution functions stay finite).
    pub fn point(&self, index: u32) -> Vec<f64> {
        let gray = index ^ (index >> 1);
        self.columns
            .iter()
            .zip(&self.shifts)
            .map(|(cols, shift)| {
                let mut x = *shift;
                for (j, c) in cols.iter().enumerate() {
                    if (gray >> j) & 1 == 1 {
                        x ^= c;
                    }
                }
                (f64::from(x) + 0.5) / 4_294_967_296.0
            })
            .collect()
    }

    /// The first `n` points.
    pub fn points(&self, n: usize) -> Vec<Vec<f64>> {
        (0..n as u32).map(|i| self.point(i)).collect()
    }
}

/// Largest sample of one design.
pub const MAX_POINTS: usize = 1 << 24;

/// A Latin hypercube of `n` points in `dims` dimensions: each coordinate's range (0, 1) is cut
/// into `n` equal strata holding one point each, strata paired across coordinates by
/// independent random permutations, the point uniform within its stratum. Seeded ChaCha8.
pub fn latin_hypercube(n: usize, dims: usize, seed: u64) -> Result<Vec<Vec<f64>>, SamplingError> {
    check("points", n, 1, MAX_POINTS)?;
    check("dimensions", dims, 1, 10_000)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = vec![vec![0.0; dims]; n];
    for d in 0..dims {
        let mut perm: Vec<usize> = (0..n).collect();
        for i in (1..n).rev() {
            let j = rng.random_range(0..=i);
            perm.swap(i, j);
        }
        for (i, row) in out.iter_mut().enumerate() {
            let u: f64 = rng.random::<f64>();
            row[d] = ((perm[i] as f64) + u.clamp(1e-12, 1.0 - 1e-12)) / n as f64;
        }
    }
    Ok(out)
}

/// How an ensemble's unit-cube points are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Sampler {
    /// Scrambled Sobol' (best for integrals, sizes a power of two).
    Sobol,
    /// Latin hypercube (one point per stratum of every input).
    LatinHypercube,
}

/// `n` points in `dims` dimensions from `sampler` with `seed`.
pub fn unit_points(
    sampler: Sampler,
    n: usize,
    dims: usize,
    seed: u64,
) -> Result<Vec<Vec<f64>>, SamplingError> {
    match sampler {
        Sampler::Sobol => {
            check("points", n, 1, MAX_POINTS)?;
            Ok(Sobol::scrambled(dims, seed)?.points(n))
        }
        Sampler::LatinHypercube => latin_hypercube(n, dims, seed),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The first points of the plain 2-D sequence (Bratley & Fox 1988, Table 1 order in
    /// Gray code): 0, (1/2, 1/2), (3/4, 1/4), (1/4, 3/4), (3/8, 5/8), (7/8, 1/8).
    #[test]
    fn plain_sequence_starts_as_published() {
        let s = Sobol::new(2).unwrap();
        let expect = [
            [0.0, 0.0],
            [0.5, 0.5],
            [0.75, 0.25],
            [0.25, 0.75],
            [0.375, 0.375],
            [0.875, 0.875],
        ];
        for (i, e) in expect.iter().enumerate() {
            let p = s.point(i as u32);
            for d in 0..2 {
                assert!(
                    (p[d] - e[d]).abs() < 1e-9,
                    "point {i} dim {d}: {p:?} vs {e:?}"
                );
            }
        }
    }

    /// Every dimension of the first 2^m points, plain or scrambled, holds one point per
    /// dyadic interval of width 2^-m (the (0, m, 1)-net property the scramble preserves).
    #[test]
    fn every_dimension_is_stratified() {
        for s in [
            Sobol::new(MAX_DIMENSIONS).unwrap(),
            Sobol::scrambled(MAX_DIMENSIONS, 7).unwrap(),
        ] {
            let pts = s.points(256);
            for d in 0..MAX_DIMENSIONS {
                let mut seen = [false; 256];
                for p in &pts {
                    seen[(p[d] * 256.0) as usize] = true;
                }
                assert!(seen.iter().all(|&b| b), "dimension {d} not stratified");
            }
        }
    }

    /// The first two dimensions form a (0, 2)-sequence, scrambled or not: the first 2^10
    /// points fill each of the 32 x 32 squares once.
    #[test]
    fn low_two_dimensional_projection_is_a_net() {
        let s = Sobol::scrambled(3, 3).unwrap();
        let mut count = vec![0u32; 1024];
        for p in s.points(1024) {
            count[(p[0] * 32.0) as usize * 32 + (p[1] * 32.0) as usize] += 1;
        }
        assert!(count.iter().all(|&c| c == 1));
    }

    #[test]
    fn latin_hypercube_fills_every_stratum() {
        let pts = latin_hypercube(50, 4, 11).unwrap();
        for d in 0..4 {
            let mut seen = [false; 50];
            for p in &pts {
                seen[(p[d] * 50.0) as usize] = true;
            }
            assert!(seen.iter().all(|&b| b));
        }
        assert_eq!(pts, latin_hypercube(50, 4, 11).unwrap());
        assert!(latin_hypercube(0, 4, 1).is_err());
    }
}
