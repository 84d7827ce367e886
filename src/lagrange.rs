//! Polynomial interpolation through `(t_i, p_i)` in Lagrange form, evaluated with the
//! barycentric formula, and its conversion to the monomial and Bezier forms.
//!
//! One polynomial through many points overshoots: as the lecture warns, beyond degree 7
//! (eight or more points) the curve swings far outside the data between the nodes, worst
//! near the ends for evenly spaced nodes (Runge's phenomenon). For smooth curves through many
//! points use piecewise cubics (Catmull-Rom, Hermite) instead.

use crate::bezier::Bezier;
use crate::error::{Error, Result, check_points, finite_param};
use crate::vector::Vector;

/// The interpolating polynomial through `(t_i, p_i)`, of degree `n - 1` for `n` nodes.
#[derive(Clone, Debug, PartialEq)]
pub struct Lagrange<V> {
    nodes: Vec<f64>,
    values: Vec<V>,
    /// Barycentric weights `w_j = 1 / prod_(k != j) ((t_j - t_k) / scale)`.
    weights: Vec<f64>,
    /// A quarter of the node range (1 for a single node): the factor every difference is
    /// divided by, which keeps the products in range.
    scale: f64,
}

impl<V: Vector> Lagrange<V> {
    /// The polynomial with `P(nodes[i]) = values[i]`. Fails when there are no nodes, the
    /// lengths differ, a value is not finite, or two nodes coincide.
    ///
    /// Cost `O(n^2)`; evaluation then costs `O(n)` per point.
    pub fn new(nodes: &[f64], values: &[V]) -> Result<Self> {
        check_points("interpolation value", values, 1)?;
        if nodes.len() != values.len() {
            return Err(Error::LengthMismatch {
                what: "interpolation nodes",
                expected: values.len(),
                found: nodes.len(),
            });
        }
        for &t in nodes {
            finite_param("interpolation node", t)?;
        }
        let mut order: Vec<usize> = (0..nodes.len()).collect();
        order.sort_by(|&a, &b| nodes[a].total_cmp(&nodes[b]));
        for w in order.windows(2) {
            if nodes[w[0]] == nodes[w[1]] {
                let (first, second) = (w[0].min(w[1]), w[0].max(w[1]));
                return Err(Error::DuplicateNode {
                    first,
                    second,
                    t: nodes[first],
                });
            }
        }
        // Scaling every difference by a quarter of the node range keeps the products in
        // range (Berrut and Trefethen, "Barycentric Lagrange Interpolation", SIAM Review
        // 46(3), 2004, section 7); the common factor cancels in the barycentric formula.
        let (lo, hi) = (nodes[order[0]], nodes[order[order.len() - 1]]);
        let c = if hi > lo { (hi - lo) / 4.0 } else { 1.0 };
        let weights = (0..nodes.len())
            .map(|j| {
                let p: f64 = (0..nodes.len())
                    .filter(|&k| k != j)
                    .map(|k| (nodes[j] - nodes[k]) / c)
                    .product();
                1.0 / p
            })
            .collect();
        Ok(Lagrange {
            nodes: nodes.to_vec(),
            values: values.to_vec(),
            weights,
            scale: c,
        })
    }

    /// The nodes `t_i`.
    pub fn nodes(&self) -> &[f64] {
        &self.nodes
    }

    /// The values `p_i`.
    pub fn values(&self) -> &[V] {
        &self.values
    }

    /// The degree, one less than the number of nodes.
    pub fn degree(&self) -> usize {
        self.nodes.len() - 1
    }

    /// The Lagrange basis polynomial `L_i(t) = prod_(j != i) (t - t_j) / (t_i - t_j)`, by
    /// the product formula. Zero for `i` out of range.
    pub fn basis(&self, i: usize, t: f64) -> f64 {
        if i >= self.nodes.len() {
            return 0.0;
        }
        let ti = self.nodes[i];
        (0..self.nodes.len())
            .filter(|&j| j != i)
            .map(|j| (t - self.nodes[j]) / (ti - self.nodes[j]))
            .product()
    }

    /// `P(t)`, by the first (modified Lagrange) barycentric formula
    /// `l(t) sum_j w_j / (t - t_j) p_j` with `l(t) = prod_k (t - t_k)`, which is backward
    /// stable for any nodes (Higham, "The numerical stability of barycentric Lagrange
    /// interpolation", IMA J. Numer. Anal. 24, 2004); the second ("true") form is not, away
    /// from the nodes of badly spread sets. Exactly `p_i` at the node `t_i`. `O(n)`.
    pub fn eval(&self, t: f64) -> V {
        let mut sum = V::ZERO;
        let mut ell = 1.0;
        for ((&tj, &pj), &wj) in self.nodes.iter().zip(&self.values).zip(&self.weights) {
            let d = (t - tj) / self.scale;
            if d == 0.0 {
                return pj;
            }
            ell *= d;
            sum += pj * (wj / d);
        }
        sum * ell
    }

    /// The monomial coefficients `a_0, ..., a_n` in `t` (lowest power first), by Newton's
    /// divided differences expanded with nested multiplication. `O(n^2)`.
    pub fn to_monomial(&self) -> Vec<V> {
        Self::newton_to_monomial(&self.nodes, &self.values)
    }

    fn newton_to_monomial(nodes: &[f64], values: &[V]) -> Vec<V> {
        let n = nodes.len();
        // Divided differences in place: c[k] = f[t_0, ..., t_k].
        let mut c = values.to_vec();
        for k in 1..n {
            for i in (k..n).rev() {
                c[i] = (c[i] - c[i - 1]) / (nodes[i] - nodes[i - k]);
            }
        }
        // p = c[n-1]; p = p (t - t_k) + c[k] for k = n-2 down to 0.
        let mut poly = vec![V::ZERO; n];
        poly[0] = c[n - 1];
        for (len, k) in (1..).zip((0..n - 1).rev()) {
            // Multiply by (t - t_k): shift up, subtract t_k times.
            for j in (0..=len).rev() {
                let up = if j > 0 { poly[j - 1] } else { V::ZERO };
                let here = if j < len { poly[j] } else { V::ZERO };
                poly[j] = up - here * nodes[k];
            }
            poly[0] += c[k];
        }
        poly
    }

    /// The same polynomial as a Bezier curve over [a, b]: `Q(u) = P(a + (b - a) u)`, built
    /// from Bernstein products of the Lagrange factors (`O(n^3)`, no power basis). Fails when
    /// `a` or `b` is not finite or `a == b`, or a coefficient overflows.
    pub fn to_bezier_on(&self, a: f64, b: f64) -> Result<Bezier<V>> {
        finite_param("interval start", a)?;
        finite_param("interval end", b)?;
        if a == b {
            return Err(Error::BadParameter {
                name: "interval end",
                value: b,
                expected: "an interval of non-zero length",
            });
        }
        let us: Vec<f64> = self.nodes.iter().map(|t| (t - a) / (b - a)).collect();
        // Each Lagrange basis polynomial is a product of linear factors
        // (u - u_k) / (u_j - u_k); their Bernstein coefficients multiply by a stable
        // recurrence (every step is a weighted average, like degree elevation), so the
        // Bezier form never passes through the ill-conditioned power basis.
        let n = us.len();
        let mut points = vec![V::ZERO; n];
        let mut coef = Vec::with_capacity(n);
        let mut next = Vec::with_capacity(n);
        for j in 0..n {
            coef.clear();
            coef.push(1.0);
            for k in (0..n).filter(|&k| k != j) {
                let d = us[j] - us[k];
                let (g0, g1) = (-us[k] / d, (1.0 - us[k]) / d);
                let m = coef.len() - 1; // current degree
                next.clear();
                for i in 0..=m + 1 {
                    let left = if i > 0 {
                        coef[i - 1] * g1 * i as f64
                    } else {
                        0.0
                    };
                    let right = if i <= m {
                        coef[i] * g0 * (m + 1 - i) as f64
                    } else {
                        0.0
                    };
                    next.push((left + right) / (m + 1) as f64);
                }
                std::mem::swap(&mut coef, &mut next);
            }
            for (p, c) in points.iter_mut().zip(&coef) {
                *p += self.values[j] * *c;
            }
        }
        Bezier::new(points)
    }

    /// The same polynomial as a Bezier curve over the range of the nodes, from the smallest
    /// to the largest. A single node gives a degree-0 curve. Fails only if a coefficient
    /// overflows.
    pub fn to_bezier(&self) -> Result<Bezier<V>> {
        let lo = self.nodes.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = self.nodes.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if hi > lo {
            self.to_bezier_on(lo, hi)
        } else {
            Bezier::from_slice(&self.values)
        }
    }
}
