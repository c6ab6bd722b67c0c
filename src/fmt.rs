//! Numbers and text as messages show them: a few significant digits (a
//! message never prints a 300-character number) and file text with its
//! control characters escaped (a file never writes raw escapes to the
//! terminal).

/// `x` with at most `digits` significant digits: plain notation for
/// magnitudes in `[1e-4, 1e6)`, scientific otherwise; trailing zeros
/// dropped. `sig(168.78098571011958, 4) = "168.8"`, `sig(-1e-300, 3) =
/// "-1e-300"`, non-finite values as `inf`, `-inf`, `NaN`.
pub fn sig(x: f64, digits: usize) -> String {
    let digits = digits.clamp(1, 17);
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if (1e-4..1e6).contains(&a) {
        let exp = a.log10().floor() as i32;
        let decimals = (digits as i32 - 1 - exp).max(0) as usize;
        let s = format!("{x:.decimals$}");
        // the rounding may have carried into a new digit (999.96 -> 1000.0)
        trim_zeros(&s)
    } else {
        let s = format!("{x:.prec$e}", prec = digits - 1);
        match s.split_once('e') {
            Some((mant, exp)) => format!("{}e{exp}", trim_zeros(mant)),
            None => s,
        }
    }
}

fn trim_zeros(s: &str) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s.to_string()
    }
}

/// An integer with thousands separators: `50,000,000`.
pub fn grouped(n: usize) -> String {
    let s = n.to_string();
    let mut out = String::with_capacity(s.len() + s.len() / 3);
    for (i, ch) in s.chars().enumerate() {
        if i > 0 && (s.len() - i) % 3 == 0 {
            out.push(',');
        }
        out.push(ch);
    }
    out
}

/// Text from a file, safe to print: control characters (including escape
/// sequences, carriage returns and newlines) as `\u{..}` escapes, and at
/// most `max` characters (then `...`).
pub fn printable(s: &str, max: usize) -> String {
    let mut out = String::new();
    for (i, ch) in s.chars().enumerate() {
        if i == max {
            out.push_str("...");
            break;
        }
        if ch.is_control() {
            out.push_str(&ch.escape_unicode().to_string());
        } else {
            out.push(ch);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn significant_digits() {
        assert_eq!(sig(168.78098571011958, 4), "168.8");
        assert_eq!(sig(84.39049285505979, 4), "84.39");
        assert_eq!(sig(-1e-300, 3), "-1e-300");
        assert_eq!(sig(1e308, 3), "1e308");
        assert_eq!(sig(0.0, 3), "0");
        assert_eq!(sig(50.0, 4), "50");
        assert_eq!(sig(0.001, 3), "0.001");
        assert_eq!(sig(999.96, 4), "1000");
        assert_eq!(sig(123456789.0, 3), "1.23e8");
        assert_eq!(sig(f64::INFINITY, 3), "inf");
        assert_eq!(sig(f64::NAN, 3), "NaN");
        for x in [1e-300, -3.3e-7, 0.12345, 7.0, 12345.678, 6.02e23] {
            assert!(sig(x, 3).len() <= 10, "{}", sig(x, 3));
            let back: f64 = sig(x, 3).parse().unwrap();
            assert!((back - x).abs() <= 5e-3 * x.abs(), "{x} -> {back}");
        }
    }

    #[test]
    fn grouping_and_escaping() {
        assert_eq!(grouped(50_000_000), "50,000,000");
        assert_eq!(grouped(999), "999");
        assert_eq!(grouped(1000), "1,000");
        assert_eq!(printable("a\u{1b}[31mb\n", 80), "a\\u{1b}[31mb\\u{a}");
        assert_eq!(printable("abcdef", 3), "abc...");
    }
}
