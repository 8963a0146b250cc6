//! The sampled signals of one run, the differences between them that the plots, the envelope
//! and the report show (tracking error, deflection, distance to the target), and their CSV form.

/// The sampled signals of one run, one entry per sample `n·Te`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Traces {
    /// Time \[s].
    pub t_s: Vec<f64>,
    /// Reference position \[m].
    pub ref_pos_m: Vec<f64>,
    /// Reference speed [m/s].
    pub ref_vel_m_s: Vec<f64>,
    /// Motor position `x1` \[m] (true, not quantised).
    pub motor_pos_m: Vec<f64>,
    /// Motor speed `v1` [m/s].
    pub motor_vel_m_s: Vec<f64>,
    /// Load position `x2` \[m].
    pub load_pos_m: Vec<f64>,
    /// Load speed `v2` [m/s].
    pub load_vel_m_s: Vec<f64>,
    /// Current applied from this sample to the next (after the drive's limit) \[A].
    pub current_a: Vec<f64>,
}

impl Traces {
    /// Number of samples.
    #[must_use]
    pub fn len(&self) -> usize {
        self.t_s.len()
    }

    /// Whether there are no samples.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.t_s.is_empty()
    }

    /// Motor tracking error `ref − x1` at sample `n` \[m].
    ///
    /// # Panics
    /// When `n` is not below [`Self::len`].
    #[must_use]
    pub fn tracking_error_m(&self, n: usize) -> f64 {
        self.ref_pos_m[n] - self.motor_pos_m[n]
    }

    /// Spring deflection `x2 − x1` at sample `n` \[m]: the spring's stretch and the load's ringing.
    ///
    /// # Panics
    /// When `n` is not below [`Self::len`].
    #[must_use]
    pub fn deflection_m(&self, n: usize) -> f64 {
        self.load_pos_m[n] - self.motor_pos_m[n]
    }

    /// Load position against the move's target, `x2 − target`, at sample `n` \[m].
    ///
    /// # Panics
    /// When `n` is not below [`Self::len`].
    #[must_use]
    pub fn load_to_target_m(&self, n: usize, target_m: f64) -> f64 {
        self.load_pos_m[n] - target_m
    }

    /// The traces as CSV with a header naming each column and its unit.
    #[must_use]
    pub fn to_csv(&self) -> String {
        let mut out = String::with_capacity(self.len() * 100);
        out.push_str("t_s,ref_pos_m,ref_vel_m_s,motor_pos_m,motor_vel_m_s,load_pos_m,load_vel_m_s,current_a\n");
        for n in 0..self.len() {
            let row = [
                self.t_s[n],
                self.ref_pos_m[n],
                self.ref_vel_m_s[n],
                self.motor_pos_m[n],
                self.motor_vel_m_s[n],
                self.load_pos_m[n],
                self.load_vel_m_s[n],
                self.current_a[n],
            ];
            let line: Vec<String> = row.iter().map(|v| format!("{v:.9e}")).collect();
            out.push_str(&line.join(","));
            out.push('\n');
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derived_signals_are_the_differences_of_the_sampled_positions() {
        let t = Traces {
            t_s: vec![0.0, 1e-3],
            ref_pos_m: vec![0.0, 0.5],
            motor_pos_m: vec![0.0, 0.375],
            load_pos_m: vec![0.0, 0.25],
            ..Traces::default()
        };
        assert_eq!(t.tracking_error_m(1), 0.125, "ref − x1");
        assert_eq!(t.deflection_m(1), -0.125, "x2 − x1");
        assert_eq!(t.load_to_target_m(1, 1.0), -0.75, "x2 − target");
    }
}
