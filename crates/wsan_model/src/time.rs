//! Virtual time: an integer number of nanoseconds.
//!
//! The rounding rule, used everywhere a config value in seconds or milliseconds becomes
//! virtual time: multiply by 10⁹ (or 10⁶) in `f64` and round to the nearest nanosecond,
//! halves away from zero (`f64::round`). Each duration is converted once, where it is
//! parsed, and all arithmetic after that is on integers.

/// Virtual time or a duration, in nanoseconds.
pub type SimTime = u64;

/// Nanoseconds in one second.
pub const NS_PER_S: u64 = 1_000_000_000;

/// The largest duration a config may give, in seconds (about 292 years, far from `u64::MAX` ns).
pub const MAX_SECONDS: f64 = 9.2e9;

/// Converts non-negative finite seconds to nanoseconds by the rounding rule, or `None`
/// when the value is negative, NaN, infinite or larger than [`MAX_SECONDS`].
pub fn seconds_to_ns(s: f64) -> Option<SimTime> {
    if !s.is_finite() || !(0.0..=MAX_SECONDS).contains(&s) {
        return None;
    }
    Some((s * 1e9).round() as u64)
}

/// Converts non-negative finite milliseconds to nanoseconds by the rounding rule.
pub fn millis_to_ns(ms: f64) -> Option<SimTime> {
    seconds_to_ns(ms / 1e3).map(|_| (ms * 1e6).round() as u64)
}

/// Seconds as `f64`, for people.
pub fn ns_to_seconds(t: SimTime) -> f64 {
    t as f64 / 1e9
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounding_rule() {
        assert_eq!(seconds_to_ns(0.1), Some(100_000_000));
        assert_eq!(seconds_to_ns(1.0), Some(NS_PER_S));
        assert_eq!(seconds_to_ns(1.5e-9), Some(2));
        assert_eq!(seconds_to_ns(0.4e-9), Some(0));
        assert_eq!(millis_to_ns(5.0), Some(5_000_000));
        assert_eq!(millis_to_ns(0.0000005), Some(1));
        assert_eq!(seconds_to_ns(-1.0), None);
        assert_eq!(seconds_to_ns(f64::NAN), None);
        assert_eq!(seconds_to_ns(f64::INFINITY), None);
        assert_eq!(seconds_to_ns(1e300), None);
    }
}
