//! Decimal numbers of the text formats (SVG, OBJ, DXF) read without the standard library's
//! general parser where one exact division gives the correctly rounded double.

/// The digits from `s[i]` on into the mantissa `m` (one multiply-add each, wrapping past 19
/// digits, where the mantissa is no longer used): where they end.
#[inline(always)]
pub(crate) fn scan_digits(s: &[u8], mut i: usize, m: &mut u64) -> usize {
    while let Some(&c) = s.get(i) {
        let d = c.wrapping_sub(b'0');
        if d > 9 {
            break;
        }
        *m = m.wrapping_mul(10).wrapping_add(d as u64);
        i += 1;
    }
    i
}

/// The powers of ten that are exact doubles.
pub(crate) const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// The whole of `b` as a decimal, where it is an optional sign and at most 19 digits with at
/// most one point among them (at least one digit, no exponent) whose mantissa is below
/// 2^53: then the mantissa and `10^fraction digits` are exact doubles and their quotient is
/// the correctly rounded value (Clinger's fast path, "How to read floating point numbers
/// accurately", PLDI 1990), which is what `str::parse::<f64>` returns. `None` for anything
/// else (exponents, long mantissas, other text), which the caller parses in full.
#[cfg(any(feature = "obj", feature = "dxf"))]
#[inline(always)]
pub(crate) fn fast(b: &[u8]) -> Option<f64> {
    fast_prefix(b, 0).and_then(|(v, end)| (end == b.len()).then_some(v))
}

/// [`fast`] on the decimal that opens `b[i..]`: its value and where its scan stopped (the
/// caller checks that the number ends there), or `None` where the fast path does not
/// apply to the digits scanned.
#[inline(always)]
pub(crate) fn fast_prefix(b: &[u8], mut i: usize) -> Option<(f64, usize)> {
    let negative = b.get(i) == Some(&b'-');
    if matches!(b.get(i), Some(b'+' | b'-')) {
        i += 1;
    }
    let mut m: u64 = 0;
    let first = i;
    i = scan_digits(b, i, &mut m);
    let mut digits = i - first;
    let mut frac = 0;
    if b.get(i) == Some(&b'.') {
        let point = i;
        i = scan_digits(b, i + 1, &mut m);
        frac = i - point - 1;
        digits += frac;
    }
    if digits == 0 || digits > 19 || m >= 1u64 << 53 {
        return None;
    }
    let v = m as f64 / POW10[frac];
    Some((if negative { -v } else { v }, i))
}

#[cfg(all(test, any(feature = "obj", feature = "dxf")))]
mod tests {
    use super::fast;

    /// xorshift64.
    fn next(state: &mut u64) -> u64 {
        *state ^= *state << 13;
        *state ^= *state >> 7;
        *state ^= *state << 17;
        *state
    }

    #[test]
    fn the_fast_path_agrees_with_the_standard_parser_bit_for_bit() {
        let mut state = 0x853C_49E6_748F_EA9B;
        let alphabet = b"0123456789012345678901234567890123456789.-+e";
        let (mut fast_ones, mut refused) = (0, 0);
        for _ in 0..300_000 {
            let len = 1 + (next(&mut state) % 24) as usize;
            let text: Vec<u8> = (0..len)
                .map(|_| alphabet[(next(&mut state) % alphabet.len() as u64) as usize])
                .collect();
            let s = std::str::from_utf8(&text).unwrap();
            match fast(&text) {
                Some(v) => {
                    fast_ones += 1;
                    let std = s.parse::<f64>().expect(s);
                    assert_eq!(v.to_bits(), std.to_bits(), "{s}");
                }
                None => refused += 1,
            }
        }
        // Cases where the fast path decides: numbers near the limits of its mantissa.
        for s in [
            "9007199254740991",
            "0.9007199254740991",
            "-900719925474099.1",
            "0.000000000000000001",
            "1.000000000000000",
            "-0",
            "+.5",
            "5.",
            "007.250",
        ] {
            let std = s.parse::<f64>().unwrap();
            assert_eq!(
                fast(s.as_bytes()).map(f64::to_bits),
                Some(std.to_bits()),
                "{s}"
            );
        }
        for s in [
            "9007199254740992",
            "1234567890123456789",
            "0.0000000000000000001",
            "1e5",
            ".",
            "-",
            "",
            "1.2.3",
            "inf",
            "1_0",
            " 1",
        ] {
            assert_eq!(fast(s.as_bytes()), None, "{s}");
        }
        assert!(
            fast_ones > 10_000 && refused > 10_000,
            "{fast_ones} / {refused}"
        );
    }
}
