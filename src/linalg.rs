//! Small linear solvers for the spline kernels: tridiagonal (Thomas), cyclic tridiagonal
//! (Sherman-Morrison) and banded symmetric positive definite (Cholesky), with vector-valued
//! right-hand sides so that every coordinate is solved at once.

use crate::vector::Vector;

/// Solves `sub[i] x[i-1] + diag[i] x[i] + sup[i] x[i+1] = rhs[i]` in place (`sub[0]` and
/// `sup[n-1]` are ignored). For diagonally dominant or symmetric positive definite systems,
/// where elimination without pivoting is stable. Returns false on a zero pivot.
pub(crate) fn tridiagonal<V: Vector>(
    sub: &[f64],
    diag: &[f64],
    sup: &[f64],
    rhs: &mut [V],
) -> bool {
    let n = rhs.len();
    if n == 0 {
        return true;
    }
    let mut c = vec![0.0; n];
    let mut beta = diag[0];
    if beta == 0.0 || !beta.is_finite() {
        return false;
    }
    rhs[0] = rhs[0] / beta;
    for i in 1..n {
        c[i - 1] = sup[i - 1] / beta;
        beta = diag[i] - sub[i] * c[i - 1];
        if beta == 0.0 || !beta.is_finite() {
            return false;
        }
        let prev = rhs[i - 1];
        rhs[i] = (rhs[i] - prev * sub[i]) / beta;
    }
    for i in (0..n - 1).rev() {
        let next = rhs[i + 1];
        rhs[i] -= next * c[i];
    }
    true
}

/// Solves the cyclic system where row 0 also has `sub[0]` at column `n-1` and row `n-1`
/// has `sup[n-1]` at column 0, by Sherman-Morrison on top of [`tridiagonal`]. Needs `n >= 3`.
pub(crate) fn cyclic_tridiagonal<V: Vector>(
    sub: &[f64],
    diag: &[f64],
    sup: &[f64],
    rhs: &mut [V],
) -> bool {
    let n = rhs.len();
    if n < 3 {
        return false;
    }
    let (alpha, beta) = (sup[n - 1], sub[0]); // A[n-1][0], A[0][n-1]
    let gamma = -diag[0];
    let mut d = diag.to_vec();
    d[0] -= gamma;
    d[n - 1] -= alpha * beta / gamma;
    if !tridiagonal(sub, &d, sup, rhs) {
        return false;
    }
    let mut u = vec![0.0; n];
    u[0] = gamma;
    u[n - 1] = alpha;
    let mut z = u;
    if !tridiagonal(sub, &d, sup, &mut z) {
        return false;
    }
    // v = (1, 0, ..., 0, beta / gamma)
    let vz = z[0] + z[n - 1] * beta / gamma;
    let denom = 1.0 + vz;
    if denom == 0.0 {
        return false;
    }
    let vy = rhs[0] + rhs[n - 1] * (beta / gamma);
    let f = vy / denom;
    for i in 0..n {
        rhs[i] -= f * z[i];
    }
    true
}

/// Solves `A x = rhs` for a symmetric positive definite band matrix of half-bandwidth `w`,
/// given as `band[i][k] = A[i][i + k]` for `k` in `0..=w`, by banded Cholesky
/// (`O(n w^2)`). Returns false when `A` is not numerically positive definite.
pub(crate) fn banded_spd<V: Vector>(band: &[Vec<f64>], w: usize, rhs: &mut [V]) -> bool {
    let n = rhs.len();
    // l[i][k] = L[i + k][i] (column i of the lower factor, below and on the diagonal).
    let mut l = vec![vec![0.0; w + 1]; n];
    for j in 0..n {
        let mut d = band[j][0];
        for k in 1..=w.min(j) {
            let x = l[j - k][k];
            d -= x * x;
        }
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let d = d.sqrt();
        l[j][0] = d;
        for k in 1..=w {
            if j + k >= n {
                break;
            }
            // A[j + k][j] - sum_m L[i][m] L[j][m] for m < j within the band.
            let mut s = band[j][k];
            for m in 1..=w {
                if m > j || k + m > w {
                    break;
                }
                s -= l[j - m][k + m] * l[j - m][m];
            }
            l[j][k] = s / d;
        }
    }
    // Forward: L y = rhs.
    for i in 0..n {
        let mut s = rhs[i];
        for k in 1..=w.min(i) {
            s -= rhs[i - k] * l[i - k][k];
        }
        rhs[i] = s / l[i][0];
    }
    // Backward: L^T x = y.
    for i in (0..n).rev() {
        let mut s = rhs[i];
        for k in 1..=w {
            if i + k >= n {
                break;
            }
            s -= rhs[i + k] * l[i][k];
        }
        rhs[i] = s / l[i][0];
    }
    true
}

/// Solves the dense `n x n` system `A x = rhs` (A row-major) in place by Gaussian
/// elimination with partial pivoting. Returns false when a pivot is zero or not finite.
pub(crate) fn dense<V: Vector>(a: &[f64], n: usize, rhs: &mut [V]) -> bool {
    let mut m = a.to_vec();
    for col in 0..n {
        let p = (col..n)
            .max_by(|&x, &y| m[x * n + col].abs().total_cmp(&m[y * n + col].abs()))
            .unwrap_or(col);
        let pv = m[p * n + col];
        if pv == 0.0 || !pv.is_finite() {
            return false;
        }
        if p != col {
            for j in 0..n {
                m.swap(p * n + j, col * n + j);
            }
            rhs.swap(p, col);
        }
        for r in col + 1..n {
            let f = m[r * n + col] / m[col * n + col];
            if f != 0.0 {
                for j in col..n {
                    m[r * n + j] -= f * m[col * n + j];
                }
                let pr = rhs[col];
                rhs[r] -= pr * f;
            }
        }
    }
    for r in (0..n).rev() {
        let mut s = rhs[r];
        for j in r + 1..n {
            s -= rhs[j] * m[r * n + j];
        }
        rhs[r] = s / m[r * n + r];
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vector::DVec2;

    fn residual(a: &dyn Fn(usize, usize) -> f64, x: &[DVec2], b: &[DVec2]) -> f64 {
        let n = x.len();
        (0..n)
            .map(|i| {
                let ax = (0..n).fold(DVec2::ZERO, |s, j| s + x[j] * a(i, j));
                (ax - b[i]).length()
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn tridiagonal_and_cyclic_solve() {
        let n = 7;
        let sub: Vec<f64> = (0..n).map(|i| 1.0 + 0.1 * i as f64).collect();
        let sup: Vec<f64> = (0..n).map(|i| 0.5 + 0.2 * i as f64).collect();
        let diag: Vec<f64> = (0..n).map(|i| 4.0 + i as f64).collect();
        let b: Vec<DVec2> = (0..n)
            .map(|i| DVec2::new(i as f64, 1.0 - i as f64))
            .collect();
        let mut x = b.clone();
        assert!(tridiagonal(&sub, &diag, &sup, &mut x));
        let a = |i: usize, j: usize| {
            if i == j {
                diag[i]
            } else if j + 1 == i {
                sub[i]
            } else if i + 1 == j {
                sup[i]
            } else {
                0.0
            }
        };
        assert!(residual(&a, &x, &b) < 1e-13);
        let mut y = b.clone();
        assert!(cyclic_tridiagonal(&sub, &diag, &sup, &mut y));
        let ac = |i: usize, j: usize| {
            if i == 0 && j == n - 1 {
                sub[0]
            } else if i == n - 1 && j == 0 {
                sup[n - 1]
            } else {
                a(i, j)
            }
        };
        assert!(residual(&ac, &y, &b) < 1e-13);
    }

    #[test]
    fn banded_cholesky_solves() {
        let n = 9;
        let w = 2;
        let a = |i: usize, j: usize| {
            let d = i.abs_diff(j);
            match d {
                0 => 6.0 + i as f64,
                1 => -1.0 - 0.1 * i.min(j) as f64,
                2 => 0.5,
                _ => 0.0,
            }
        };
        let band: Vec<Vec<f64>> = (0..n)
            .map(|i| {
                (0..=w)
                    .map(|k| if i + k < n { a(i, i + k) } else { 0.0 })
                    .collect()
            })
            .collect();
        let b: Vec<DVec2> = (0..n)
            .map(|i| DVec2::new(i as f64, (i * i) as f64))
            .collect();
        let mut x = b.clone();
        assert!(banded_spd(&band, w, &mut x));
        assert!(residual(&a, &x, &b) < 1e-12);
    }
}
