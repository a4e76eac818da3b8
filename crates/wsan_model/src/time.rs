//! Virtual time: an integer number of nanoseconds.
//!
//! The rounding rule, used everywhere a config value in seconds or milliseconds becomes
//! virtual time: multiply by 10⁹ (or 10⁶) in `f64` and round to the nearest nanosecond,
//! halves away from zero (`f64::round`). Each duration is converted once, where it is
//! parsed, and all arithmetic after that is on integers, checked: a time that would lie
//! beyond the clock's range ([`CLOCK_MAX_NS`], about 1.8·10¹⁰ s) is *never* — the event it
//! would schedule does not happen — never a wrapped number.

/// Virtual time or a duration, in nanoseconds.
pub type SimTime = u64;

/// Nanoseconds in one second.
pub const NS_PER_S: u64 = 1_000_000_000;

/// The largest duration a config may give, in seconds (about 292 years): half the clock, so
/// that any two configured durations add up inside it.
pub const MAX_SECONDS: f64 = 9.2e9;

/// The last instant of the clock.
pub const CLOCK_MAX_NS: SimTime = u64::MAX;

/// The clock's range in seconds (about 1.8·10¹⁰).
pub const CLOCK_MAX_SECONDS: f64 = u64::MAX as f64 / 1e9;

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

/// A derived duration in seconds (a step time, a front's travel time) as nanoseconds by the
/// rounding rule, or `None` when it does not fit the clock: such a time is never reached.
pub fn seconds_to_clock(s: f64) -> Option<SimTime> {
    let ns = (s * 1e9).round();
    // `u64::MAX as f64` rounds up to 2^64, which itself does not fit.
    (s.is_finite() && s >= 0.0 && ns < u64::MAX as f64).then_some(ns as u64)
}

/// `t + d`, or `None` (never) past the end of the clock.
pub fn after(t: SimTime, d: SimTime) -> Option<SimTime> {
    t.checked_add(d)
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
        assert_eq!(seconds_to_ns(9.3e9), None);
    }

    #[test]
    fn derived_times_fit_the_clock_or_are_never() {
        assert_eq!(seconds_to_clock(1.5), Some(1_500_000_000));
        assert_eq!(seconds_to_clock(1.8e10), Some(18_000_000_000_000_000_000));
        assert_eq!(seconds_to_clock(1.9e10), None);
        assert_eq!(seconds_to_clock(f64::INFINITY), None);
        assert_eq!(seconds_to_clock(-0.5), None);
        assert_eq!(after(u64::MAX - 1, 1), Some(u64::MAX));
        assert_eq!(after(u64::MAX, 1), None);
    }
}
