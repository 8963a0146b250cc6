//! Robust statistics the fits share: a median, and the RMS of the white noise on a sampled signal
//! read from its second differences.

/// The median of `values` (for an even count the upper of the two middle ones; `values` is
/// reordered), 0 for none.
pub(super) fn median(values: &mut [f64]) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    let middle = values.len() / 2;
    *values.select_nth_unstable_by(middle, f64::total_cmp).1
}

/// The RMS of the white noise on the sampled `signal` [its unit]: the median absolute second
/// difference over `0.6745·√6` (white noise's second difference has six times its variance, and
/// the median absolute value of a normal variable is 0.6745 of its standard deviation; the median
/// ignores the motion's own second difference, small between samples of a motion sampled many
/// times its frequencies). 0 for fewer than three samples, and for a quantised signal that holds
/// still between its steps.
pub(super) fn white_noise_rms(signal: &[f64]) -> f64 {
    let mut second: Vec<f64> = signal
        .windows(3)
        .map(|w| (w[2] - 2.0 * w[1] + w[0]).abs())
        .collect();
    median(&mut second) / (0.6745 * 6.0_f64.sqrt())
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng as _;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution as _, Normal};

    use super::*;

    #[test]
    fn the_median_is_the_middle_value_and_zero_for_none() {
        assert_eq!(median(&mut []), 0.0);
        assert_eq!(median(&mut [3.0]), 3.0);
        assert_eq!(median(&mut [5.0, 1.0, 4.0]), 4.0);
        assert_eq!(median(&mut [4.0, 1.0, 3.0, 2.0]), 3.0);
    }

    /// White noise of 2 µm on a slow sine of 10 mm reads 2 µm within 3 %; the sine alone reads
    /// its own second difference, the median of `|A·ω²·Te²·sin|`, `A·ω²·Te²/√2` over
    /// `0.6745·√6` (0.17 µm), within 2 %.
    #[test]
    fn the_noise_rms_reads_white_noise_not_the_motion() {
        let noise = Normal::new(0.0, 2e-6).expect("a normal law");
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let motion: Vec<f64> = (0..20_000)
            .map(|n| 0.01 * (std::f64::consts::TAU * 2.0 * f64::from(n) * 5e-4).sin())
            .collect();
        let noisy: Vec<f64> = motion.iter().map(|x| x + noise.sample(&mut rng)).collect();
        let rms = white_noise_rms(&noisy);
        assert!((rms - 2e-6).abs() < 0.03 * 2e-6, "{rms} m");
        let omega = std::f64::consts::TAU * 2.0;
        let own = 0.01 * (omega * 5e-4).powi(2) / 2.0_f64.sqrt() / (0.6745 * 6.0_f64.sqrt());
        let read = white_noise_rms(&motion);
        assert!((read - own).abs() < 0.02 * own, "{read} m against {own} m");
        assert_eq!(white_noise_rms(&[1.0, 2.0]), 0.0);
    }
}
