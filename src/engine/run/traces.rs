//! The sampled signals of one run, and their CSV form.

/// The sampled signals of one run, one entry per sample `n·Te`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Traces {
    /// Time [s].
    pub t_s: Vec<f64>,
    /// Reference position [m].
    pub ref_pos_m: Vec<f64>,
    /// Reference speed [m/s].
    pub ref_vel_m_s: Vec<f64>,
    /// Motor position `x1` [m] (true, not quantised).
    pub motor_pos_m: Vec<f64>,
    /// Motor speed `v1` [m/s].
    pub motor_vel_m_s: Vec<f64>,
    /// Load position `x2` [m].
    pub load_pos_m: Vec<f64>,
    /// Load speed `v2` [m/s].
    pub load_vel_m_s: Vec<f64>,
    /// Current applied from this sample to the next (after the drive's limit) [A].
    pub current_a: Vec<f64>,
}

impl Traces {
    /// Empty traces with room for `n` samples.
    #[must_use]
    pub fn with_capacity(n: usize) -> Self {
        Self {
            t_s: Vec::with_capacity(n),
            ref_pos_m: Vec::with_capacity(n),
            ref_vel_m_s: Vec::with_capacity(n),
            motor_pos_m: Vec::with_capacity(n),
            motor_vel_m_s: Vec::with_capacity(n),
            load_pos_m: Vec::with_capacity(n),
            load_vel_m_s: Vec::with_capacity(n),
            current_a: Vec::with_capacity(n),
        }
    }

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
