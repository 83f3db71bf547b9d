//! The dense (3 ns)² systems of the implicit contact update: their index and an LU solve
//! with partial pivoting (its own, not nalgebra's or faer's: their back substitution sums in
//! another order, so the passage's numbers would not stay bit for bit the same).

/// Index into the (3 ns)² flexibility / Jacobian matrices.
pub(super) fn idx(ns: usize, i: usize, a: usize, j: usize, b: usize) -> usize {
    (3 * i + a) * 3 * ns + 3 * j + b
}

/// Solves the dense system A x = b in place (partial pivoting); b becomes x.
pub(super) fn solve_dense(a: &mut [f64], b: &mut [f64], n: usize) -> Result<(), ()> {
    for c in 0..n {
        let mut p = c;
        for r in c + 1..n {
            if a[r * n + c].abs() > a[p * n + c].abs() {
                p = r;
            }
        }
        if a[p * n + c].abs().partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return Err(());
        }
        if p != c {
            for k in 0..n {
                a.swap(c * n + k, p * n + k);
            }
            b.swap(c, p);
        }
        let piv = a[c * n + c];
        for r in c + 1..n {
            let l = a[r * n + c] / piv;
            if l != 0.0 {
                for k in c..n {
                    a[r * n + k] -= l * a[c * n + k];
                }
                b[r] -= l * b[c];
            }
        }
    }
    for c in (0..n).rev() {
        let mut s = b[c];
        for k in c + 1..n {
            s -= a[c * n + k] * b[k];
        }
        b[c] = s / a[c * n + c];
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Dense solve against a hand-checked 3×3 system (exact to 1e-12).
    #[test]
    fn dense_solve() {
        let mut a = vec![2.0, 1.0, 0.0, 1.0, 3.0, 1.0, 0.0, 1.0, 4.0];
        let x = [1.0, -2.0, 0.5];
        let mut b = vec![
            2.0 * x[0] + x[1],
            x[0] + 3.0 * x[1] + x[2],
            x[1] + 4.0 * x[2],
        ];
        solve_dense(&mut a, &mut b, 3).expect("regular");
        for (g, w) in b.iter().zip(x) {
            assert!((g - w).abs() < 1e-12, "{g} vs {w}");
        }
    }
}
