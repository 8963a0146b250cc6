//! A rigid axis simulated for the rigid fit's tests (included by path): `m·ẍ = F − fv·ẋ −
//! fc·sgn(ẋ) − f0` integrated finely (RK4, 20 steps a sample) between 1 kHz samples, in closed
//! loop under a PD position loop tracking a sum of three sines, recorded as a drive's scope does:
//! the encoder's quantised position and the commanded force (held over the next sample, so half
//! a sample ahead of the position), with noise and a delay if asked.

use rand::SeedableRng as _;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution as _, Normal};
use std::f64::consts::TAU;

/// A rigid axis `m·ẍ = F − fv·ẋ − fc·sgn(ẋ) − f0` and how it is recorded.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Axis {
    pub(crate) mass_kg: f64,
    pub(crate) viscous_n_s_per_m: f64,
    pub(crate) dry_n: f64,
    pub(crate) constant_n: f64,
    /// The position loop's bandwidth \[Hz].
    pub(crate) bandwidth_hz: f64,
    /// The reference's amplitude \[m] (a sum of three sines of that amplitude each).
    pub(crate) amplitude_m: f64,
    /// The reference's lowest frequency \[Hz].
    pub(crate) lowest_hz: f64,
    /// The record's length \[s] at 1 kHz.
    pub(crate) duration_s: f64,
    /// The encoder count \[m].
    pub(crate) count_m: f64,
    /// The white noise on the recorded force (1 σ) \[N].
    pub(crate) force_noise_n: f64,
    /// Samples by which the recorded force leads the force that acts.
    pub(crate) delay_samples: usize,
    pub(crate) seed: u64,
}

impl Axis {
    pub(crate) fn new(mass_kg: f64, viscous_n_s_per_m: f64, dry_n: f64, constant_n: f64) -> Self {
        Self {
            mass_kg,
            viscous_n_s_per_m,
            dry_n,
            constant_n,
            bandwidth_hz: 10.0,
            amplitude_m: 0.02,
            lowest_hz: 0.4,
            duration_s: 10.0,
            count_m: 1e-6,
            force_noise_n: 0.0,
            delay_samples: 0,
            seed: 1,
        }
    }

    /// The acceleration at speed `v` under the force `f`; Coulomb friction smoothed over
    /// 0.1 mm/s, far below the speeds the fit uses.
    fn acceleration(&self, v: f64, f: f64) -> f64 {
        (f - self.viscous_n_s_per_m * v - self.dry_n * (v / 1e-4).tanh() - self.constant_n)
            / self.mass_kg
    }

    /// The reference and its speed at `t`.
    fn reference(&self, t: f64) -> (f64, f64) {
        [1.0, 2.3, 5.7].iter().fold((0.0, 0.0), |(x, v), k| {
            let w = TAU * self.lowest_hz * k;
            (
                x + self.amplitude_m * (w * t).sin(),
                v + self.amplitude_m * w * (w * t).cos(),
            )
        })
    }

    /// The record: time \[s], the encoder's position \[m] and the recorded force \[N].
    pub(crate) fn record(&self) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let dt = 1e-3;
        let n = (self.duration_s / dt) as usize;
        let w = TAU * self.bandwidth_hz;
        let (kp, kd) = (self.mass_kg * w * w, 2.0 * 0.7 * w * self.mass_kg);
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let noise = Normal::new(0.0, self.force_noise_n.max(1e-300)).expect("a normal");
        let quantise = |x: f64| {
            if self.count_m > 0.0 {
                (x / self.count_m).round() * self.count_m
            } else {
                x
            }
        };
        let (mut x, mut v) = (0.0_f64, 0.0_f64);
        let mut last = quantise(x);
        let (mut t_s, mut position, mut commanded) = (vec![], vec![], vec![]);
        for k in 0..n {
            let t = k as f64 * dt;
            let measured = quantise(x);
            let speed = (measured - last) / dt;
            last = measured;
            let (xr, vr) = self.reference(t);
            // The loop holds the constant force by its integral in a real drive; here the
            // reference's feedforward and a known offset compensation keep it simple.
            let f = kp * (xr - measured) + kd * (vr - speed) + self.constant_n;
            t_s.push(t);
            position.push(measured);
            commanded.push(f);
            // The force that acts is the one commanded `delay_samples` before.
            let acting = commanded[k.saturating_sub(self.delay_samples)];
            let steps = 20;
            let h = dt / f64::from(steps);
            for _ in 0..steps {
                let a1 = self.acceleration(v, acting);
                let a2 = self.acceleration(v + 0.5 * h * a1, acting);
                let a3 = self.acceleration(v + 0.5 * h * a2, acting);
                let a4 = self.acceleration(v + h * a3, acting);
                x += h * (v + h / 6.0 * (a1 + a2 + a3));
                v += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
            }
        }
        // The force recorded at sample k is the one acting over the following step.
        let recorded: Vec<f64> = (0..n)
            .map(|k| {
                commanded[k.saturating_sub(self.delay_samples)]
                    + if self.force_noise_n > 0.0 {
                        noise.sample(&mut rng)
                    } else {
                        0.0
                    }
            })
            .collect();
        (t_s, position, recorded)
    }
}

/// A record like a real ball-screw axis's: 1 kHz, 25 s, closed loop, M 95.1 kg, fv 203.5 N·s/m,
/// fc 20.4 N, f0 −3.16 N, the force a voltage command × 35.15 N/V (here the force itself, with
/// white noise of 1 mV of command on it).
pub(crate) fn ball_screw() -> Axis {
    let mut axis = Axis::new(95.1, 203.5, 20.4, -3.16);
    axis.duration_s = 25.0;
    axis.amplitude_m = 0.03;
    axis.lowest_hz = 0.2;
    axis.bandwidth_hz = 8.0;
    axis.count_m = 1e-6;
    axis.force_noise_n = 35.15 * 1e-3;
    axis
}
