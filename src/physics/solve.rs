//! The dense linear solve of the many-walker deck equation (MODEL.md,
//! "Many walkers"): `n_m x n_m`, not symmetric.

/// Solves `matrix x = rhs` (n x n, row-major) by Gaussian elimination with
/// partial pivoting; the solution replaces `rhs`. `None` if singular.
pub fn solve_in_place(n: usize, matrix: &mut [f64], rhs: &mut [f64]) -> Option<()> {
    for col in 0..n {
        let pivot = (col..n).max_by(|&a, &b| {
            matrix[a * n + col]
                .abs()
                .total_cmp(&matrix[b * n + col].abs())
        })?;
        if matrix[pivot * n + col] == 0.0 || matrix[pivot * n + col].is_nan() {
            return None;
        }
        if pivot != col {
            for c in 0..n {
                matrix.swap(pivot * n + c, col * n + c);
            }
            rhs.swap(pivot, col);
        }
        let diagonal = matrix[col * n + col];
        for row in col + 1..n {
            let factor = matrix[row * n + col] / diagonal;
            if factor != 0.0 {
                for c in col..n {
                    matrix[row * n + c] -= factor * matrix[col * n + c];
                }
                rhs[row] -= factor * rhs[col];
            }
        }
    }
    for row in (0..n).rev() {
        let mut sum = rhs[row];
        for c in row + 1..n {
            sum -= matrix[row * n + c] * rhs[c];
        }
        rhs[row] = sum / matrix[row * n + row];
    }
    Some(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_with_pivoting_and_refuses_singular_systems() {
        let mut m = vec![0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1.0];
        let mut b = vec![5.0, 3.0, 7.0];
        solve_in_place(3, &mut m, &mut b).unwrap();
        let m0 = [0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1.0];
        for r in 0..3 {
            let lhs: f64 = (0..3).map(|c| m0[r * 3 + c] * b[c]).sum();
            assert!((lhs - [5.0, 3.0, 7.0][r]).abs() < 1e-12);
        }
        assert!(solve_in_place(2, &mut [1.0, 2.0, 2.0, 4.0], &mut [1.0, 1.0]).is_none());
    }
}
