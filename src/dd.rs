//! Double-double arithmetic (an unevaluated sum `hi + lo` of two f64, about 106 bits), for the
//! few kernels whose conditioning needs it, such as Bernstein <-> monomial conversion.
//!
//! The error-free transformations are Knuth's TwoSum and the FMA form of TwoProduct; see
//! Muller et al., "Handbook of Floating-Point Arithmetic", 2nd ed., sections 4.3 and 4.4.

/// A double-double number, normalized so that `|lo| <= ulp(hi) / 2`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Dd {
    pub hi: f64,
    pub lo: f64,
}

/// `a + b = s + e` exactly, for any `a`, `b`.
#[inline]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    let e = (a - (s - bb)) + (b - bb);
    (s, e)
}

/// `a + b = s + e` exactly, when `|a| >= |b|` (or `a` is zero).
#[inline]
fn fast_two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    (s, b - (s - a))
}

impl Dd {
    /// The exact value of one f64.
    #[inline]
    pub fn from(x: f64) -> Dd {
        Dd { hi: x, lo: 0.0 }
    }

    /// The nearest f64 (up to the last bit of `lo`).
    #[inline]
    pub fn to_f64(self) -> f64 {
        self.hi + self.lo
    }

    /// `self + other`, relative error about 2^-104.
    #[inline]
    pub fn add(self, other: Dd) -> Dd {
        let (s, e) = two_sum(self.hi, other.hi);
        let (t, f) = two_sum(self.lo, other.lo);
        let (s, e) = fast_two_sum(s, e + t);
        let (hi, lo) = fast_two_sum(s, e + f);
        Dd { hi, lo }
    }

    /// `self - other`.
    #[inline]
    pub fn sub(self, other: Dd) -> Dd {
        self.add(Dd {
            hi: -other.hi,
            lo: -other.lo,
        })
    }

    /// `self * c` for an f64 `c`.
    #[inline]
    pub fn mul_f64(self, c: f64) -> Dd {
        let p = self.hi * c;
        let e = self.hi.mul_add(c, -p);
        let (hi, lo) = fast_two_sum(p, e + self.lo * c);
        Dd { hi, lo }
    }

    /// `self / c` for an f64 `c`.
    #[inline]
    pub fn div_f64(self, c: f64) -> Dd {
        let q1 = self.hi / c;
        // The remainder self - q1 * c, with q1 * c exact as a double-double.
        let p = q1 * c;
        let pe = q1.mul_add(c, -p);
        let r = self.sub(Dd { hi: p, lo: pe });
        let q2 = r.to_f64() / c;
        let (hi, lo) = fast_two_sum(q1, q2);
        Dd { hi, lo }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sums_keep_what_f64_loses() {
        let x = Dd::from(1.0).add(Dd::from(1e-20));
        assert_eq!((x.hi, x.lo), (1.0, 1e-20));
        assert_eq!(x.sub(Dd::from(1.0)).to_f64(), 1e-20);
    }

    #[test]
    fn products_and_quotients_are_nearly_exact() {
        let third = Dd::from(1.0).div_f64(3.0);
        // 3 * (1/3) in double-double is 1 to about 2^-104.
        let back = third.mul_f64(3.0);
        assert!((back.sub(Dd::from(1.0))).to_f64().abs() < 1e-31);
        assert_eq!(third.hi, 1.0 / 3.0);
        assert!(third.lo != 0.0);
    }
}
