//! A ground motion given as data (a record, a table of accelerations,
//! velocities or displacements), held as uniformly sampled acceleration,
//! velocity and displacement that agree exactly: the acceleration is
//! piecewise linear between samples, and the velocity and displacement are
//! its exact integrals, so a boundary evaluates them at any step time
//! without a resampling error.

#[derive(Clone, Debug, PartialEq)]
pub struct Motion {
    /// Sample interval (s); sample `k` is at `t = k h`.
    pub h: f64,
    pub acc: Vec<f64>,
    pub vel: Vec<f64>,
    pub disp: Vec<f64>,
    /// What was done to the data (units, integration, filter, baseline
    /// correction and its size), for `demwave plan`.
    pub note: String,
}

impl Motion {
    /// The record's length (s).
    pub fn duration(&self) -> f64 {
        (self.acc.len() - 1) as f64 * self.h
    }

    /// Sample interval and the offset into it, or `None` outside the record.
    fn locate(&self, t: f64) -> Option<(usize, f64)> {
        if !(0.0..=self.duration()).contains(&t) {
            return None;
        }
        let k = ((t / self.h) as usize).min(self.acc.len() - 2);
        Some((k, t - k as f64 * self.h))
    }

    /// Acceleration at `t` (zero outside the record).
    pub fn acceleration(&self, t: f64) -> f64 {
        let Some((k, tau)) = self.locate(t) else { return 0.0 };
        let slope = (self.acc[k + 1] - self.acc[k]) / self.h;
        self.acc[k] + slope * tau
    }

    /// Velocity at `t`: the exact integral of the piecewise-linear
    /// acceleration (zero before the record, its final value after it: a
    /// baseline correction makes that zero, so the ground comes to rest).
    pub fn velocity(&self, t: f64) -> f64 {
        let Some((k, tau)) = self.locate(t) else {
            return if t <= 0.0 { 0.0 } else { *self.vel.last().unwrap() };
        };
        let slope = (self.acc[k + 1] - self.acc[k]) / self.h;
        self.vel[k] + self.acc[k] * tau + 0.5 * slope * tau * tau
    }

    /// Displacement at `t` (before the record: zero; after it: moving on
    /// at the final velocity).
    pub fn displacement(&self, t: f64) -> f64 {
        if t <= 0.0 {
            return 0.0;
        }
        let Some((k, tau)) = self.locate(t) else {
            return self.disp.last().unwrap() + self.vel.last().unwrap() * (t - self.duration());
        };
        let slope = (self.acc[k + 1] - self.acc[k]) / self.h;
        self.disp[k] + self.vel[k] * tau + 0.5 * self.acc[k] * tau * tau + slope * tau * tau * tau / 6.0
    }
}
