//! Numbers as people read them in tables, reports and file names.

/// `v` with at most 6 significant digits and no trailing zeros.
pub fn round_sig(v: f64) -> String {
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

/// `v` with 4 significant digits, without trailing zeros.
pub fn sig(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{}", v + 0.0);
    }
    let digits = (3 - v.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.digits$}");
    let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.') } else { &s };
    if s == "-0" { "0".into() } else { s.to_string() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn four_significant_digits() {
        assert_eq!(sig(12.3456), "12.35");
        assert_eq!(sig(0.0012346), "0.001235");
        assert_eq!(sig(33.40), "33.4");
        assert_eq!(sig(12345.6), "12346");
        assert_eq!(sig(-0.0), "0");
        assert_eq!(sig(4.0), "4");
    }
}
