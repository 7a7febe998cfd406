//! Byte sizes for people: parsed from `--max-memory`-style text and printed in messages. A
//! leaf module (no crate imports), so errors and memory budgets can both use it.

/// A size such as `8G`, `500M`, `64K` or `123456` (bytes; powers of 1024).
///
/// ```
/// use locomap::bytes::parse_size;
/// assert_eq!(parse_size("8G"), Some(8 << 30));
/// assert_eq!(parse_size("1.5GiB"), Some(3 << 29));
/// assert_eq!(parse_size("4096"), Some(4096));
/// assert_eq!(parse_size("-1G"), None);
/// assert_eq!(parse_size("lots"), None);
/// ```
pub fn parse_size(s: &str) -> Option<u64> {
    let s = s.trim();
    let (num, unit) = match s.find(|c: char| c.is_ascii_alphabetic()) {
        Some(i) => (&s[..i], s[i..].to_ascii_uppercase()),
        None => (s, String::new()),
    };
    let factor: u64 = match unit.trim_end_matches("IB").trim_end_matches('B') {
        "" => 1,
        "K" => 1 << 10,
        "M" => 1 << 20,
        "G" => 1 << 30,
        "T" => 1 << 40,
        _ => return None,
    };
    let v: f64 = num.trim().parse().ok()?;
    (v.is_finite() && v > 0.0).then_some((v * factor as f64) as u64)
}

/// `n` bytes for people: "12.8 GiB", "640 MiB", "12 KiB".
///
/// ```
/// use locomap::bytes::human;
/// assert_eq!(human(12 << 30), "12.0 GiB");
/// assert_eq!(human(640 << 20), "640 MiB");
/// assert_eq!(human(12 << 10), "12 KiB");
/// ```
pub fn human(n: u64) -> String {
    let gb = n as f64 / (1u64 << 30) as f64;
    if gb >= 1.0 {
        format!("{gb:.1} GiB")
    } else if n >= 1 << 20 {
        format!("{:.0} MiB", n as f64 / (1u64 << 20) as f64)
    } else {
        format!("{:.0} KiB", n as f64 / 1024.0)
    }
}
