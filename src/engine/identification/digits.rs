//! The identified figures as text: a value with the decimals its unit asks for and never fewer
//! than four significant digits (no `0.000 kg` for a 30 g mass), and a relative bound as a
//! percentage. Every fit's text (rigid, flexible, ringing) writes its numbers with it; nothing
//! here decides which figures are shown.

/// Significant digits a figure keeps at least.
pub const SIGNIFICANT_DIGITS: i64 = 4;

/// `value` with `decimals` decimals, more where needed so that at least
/// [`SIGNIFICANT_DIGITS`] significant digits show; `—` for a value that is not finite.
#[must_use]
pub fn figure_text(value: f64, decimals: usize) -> String {
    if !value.is_finite() {
        return "—".to_owned();
    }
    let magnitude = if value == 0.0 {
        0
    } else {
        value.abs().log10().floor() as i64
    };
    let needed = (SIGNIFICANT_DIGITS - 1 - magnitude).clamp(0, 15) as usize;
    let decimals = decimals.max(needed);
    format!("{value:.decimals$}")
}

/// `value unit`, the value as [`figure_text`] writes it with `decimals`; the value alone for
/// an empty `unit`.
#[must_use]
pub fn quantity_text(value: f64, decimals: usize, unit: &str) -> String {
    let number = figure_text(value, decimals);
    if unit.is_empty() {
        number
    } else {
        format!("{number} {unit}")
    }
}

/// `value` with `digits` significant digits (none dropped before the decimal point: 12345 with
/// 2 is `12345`); `—` for a value that is not finite. For a bound or a level, which needs few.
#[must_use]
pub fn significant_text(value: f64, digits: usize) -> String {
    if !value.is_finite() {
        return "—".to_owned();
    }
    let magnitude = if value == 0.0 {
        0
    } else {
        value.abs().log10().floor() as i64
    };
    let decimals = (digits as i64 - 1 - magnitude).clamp(0, 15) as usize;
    format!("{value:.decimals$}")
}

/// A relative 95 % bound as a percentage: two decimals, two significant digits below a
/// hundredth of a per cent; `—` for one that is not finite.
#[must_use]
pub fn percent_text(relative: f64) -> String {
    let percent = 100.0 * relative;
    if !percent.is_finite() {
        "—".to_owned()
    } else if percent < 0.01 {
        format!("{percent:.1e}")
    } else {
        format!("{percent:.2}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_figure_keeps_its_decimals_and_at_least_four_significant_digits() {
        assert_eq!(figure_text(0.030_12, 3), "0.03012", "a 30 g mass");
        assert_eq!(figure_text(0.000_123_456, 3), "0.0001235");
        assert_eq!(figure_text(20.0, 3), "20.000", "the decimals asked");
        assert_eq!(
            figure_text(127.04, 0),
            "127.0",
            "four digits of a small stiffness"
        );
        assert_eq!(
            figure_text(127_040.0, 0),
            "127040",
            "no decimal a large one needs"
        );
        assert_eq!(figure_text(-3.1648, 1), "-3.165");
        assert_eq!(figure_text(0.0, 2), "0.000");
        assert_eq!(figure_text(f64::NAN, 2), "—", "never NaN");
        assert_eq!(figure_text(f64::INFINITY, 2), "—", "never inf");
    }

    #[test]
    fn a_quantity_and_a_level_keep_their_digits() {
        assert_eq!(quantity_text(0.000_123_456, 4, "kg"), "0.0001235 kg");
        assert_eq!(quantity_text(0.095_108_9, 4, "kg"), "0.09511 kg");
        assert_eq!(quantity_text(95.108_9, 4, "kg"), "95.1089 kg");
        assert_eq!(quantity_text(-3.164_8, 4, "N"), "-3.1648 N");
        assert_eq!(quantity_text(0.0, 4, "N"), "0.0000 N");
        assert_eq!(quantity_text(f64::NAN, 4, "N"), "— N");
        assert_eq!(quantity_text(2.5, 1, ""), "2.500");
        assert_eq!(significant_text(20.39, 3), "20.4");
        assert_eq!(significant_text(0.004_37, 2), "0.0044");
        assert_eq!(significant_text(12_345.0, 2), "12345");
        assert_eq!(significant_text(f64::INFINITY, 2), "—");
    }

    #[test]
    fn a_bound_keeps_two_significant_digits_when_small() {
        assert_eq!(percent_text(0.0123), "1.23");
        assert_eq!(percent_text(4.2e-6), "4.2e-4");
        assert_eq!(percent_text(f64::NAN), "—");
    }
}
