//! The rigid fit's figures as text: a value with four significant digits at least, a bound
//! or a level with a few. Nothing here decides what is shown.

/// `value unit` with four significant digits at least: four decimals, more below 1.
#[must_use]
pub(super) fn value_text(value: f64, unit: &str) -> String {
    let magnitude = if value == 0.0 || !value.is_finite() {
        0
    } else {
        value.abs().log10().floor() as i64
    };
    let decimals = (3 - magnitude).clamp(4, 15) as usize;
    let number = if value.is_finite() {
        format!("{value:.decimals$}")
    } else {
        "—".to_owned()
    };
    if unit.is_empty() {
        number
    } else {
        format!("{number} {unit}")
    }
}

/// `value` with `digits` significant digits (none dropped before the decimal point); `—` for
/// a value that is not finite.
#[must_use]
pub(super) fn significant(value: f64, digits: usize) -> String {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_small_value_keeps_four_significant_digits_and_a_large_one_four_decimals() {
        assert_eq!(value_text(0.000_123_456, "kg"), "0.0001235 kg");
        assert_eq!(value_text(0.095_108_9, "kg"), "0.09511 kg");
        assert_eq!(value_text(95.108_9, "kg"), "95.1089 kg");
        assert_eq!(value_text(-3.164_8, "N"), "-3.1648 N");
        assert_eq!(value_text(0.0, "N"), "0.0000 N");
        assert_eq!(value_text(f64::NAN, "N"), "— N");
        assert_eq!(significant(20.39, 3), "20.4");
        assert_eq!(significant(0.004_37, 2), "0.0044");
    }
}
