//! A material's declared damping: Rayleigh, `C = alpha M + beta K`.

use std::f64::consts::PI;

/// Rayleigh damping of a material: a drag `alpha m v` (and `alpha I w`) on
/// its disks and dashpots `beta k` beside every spring of its contacts and
/// bonds. Its damping ratio at the angular frequency `w` is
/// `alpha / (2 w) + beta w / 2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rayleigh {
    /// Mass-proportional coefficient, 1/s.
    pub alpha: f64,
    /// Stiffness-proportional coefficient, s.
    pub beta: f64,
    /// As declared: the ratio and the two frequencies (Hz) it holds at,
    /// or none when the coefficients were given.
    pub ratio_at: Option<(f64, f64, f64)>,
}

impl Rayleigh {
    /// The coefficients that give the damping ratio `ratio` at the
    /// frequencies `f1` and `f2` (Hz): `alpha = 2 xi w1 w2 / (w1 + w2)`,
    /// `beta = 2 xi / (w1 + w2)`.
    pub fn from_ratio(ratio: f64, f1: f64, f2: f64) -> Rayleigh {
        let (w1, w2) = (2.0 * PI * f1, 2.0 * PI * f2);
        Rayleigh { alpha: 2.0 * ratio * w1 * w2 / (w1 + w2), beta: 2.0 * ratio / (w1 + w2), ratio_at: Some((ratio, f1, f2)) }
    }

    /// The damping ratio at frequency `f` (Hz).
    pub fn ratio(&self, f: f64) -> f64 {
        let w = 2.0 * PI * f;
        self.alpha / (2.0 * w) + 0.5 * self.beta * w
    }

    /// One line for `demwave plan`: the coefficients and the ratio at a
    /// few frequencies.
    pub fn describe(&self) -> String {
        let declared = match self.ratio_at {
            Some((x, f1, f2)) => format!("ratio {x} at {f1} and {f2} Hz: "),
            None => String::new(),
        };
        let at: Vec<String> = [0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0].iter().map(|&f| format!("{:.4} at {f} Hz", self.ratio(f))).collect();
        format!("Rayleigh, {declared}alpha = {:.5e} /s, beta = {:.5e} s; damping ratio {}", self.alpha, self.beta, at.join(", "))
    }
}

pub use crate::model::relaxation::MECHANISMS;

/// Frequency-independent damping (the same ratio at every frequency of a
/// band, as SHAKE's complex modulus `G (1 + 2 i xi)`), held by a
/// generalized Maxwell body on each bond spring: `F = F_el - sum z_l`,
/// `dz_l/dt = w_l (Y_l F_el - z_l)`, so that the spring's modulus is
/// `M_U (1 - sum Y_l w_l / (w_l + i w))`. The relaxation frequencies `w_l`
/// are spread evenly in log across the band and the weights `Y_l` fitted
/// (least squares, the exact ratio `Im M / 2 Re M` at `2 N - 1`
/// frequencies across it); the unrelaxed stiffness `M_U` is the declared
/// one over `Re M / M_U` at the band's middle (its geometric mean), so
/// that the declared modulus holds there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstantQ {
    pub ratio: f64,
    /// The band, Hz.
    pub band: (f64, f64),
    /// Relaxation angular frequencies (rad/s) and weights.
    pub omega: [f64; MECHANISMS],
    pub weight: [f64; MECHANISMS],
    /// Unrelaxed over declared stiffness.
    pub unrelaxed: f64,
}

impl ConstantQ {
    /// The fit for `ratio` over `band` (Hz); none when the least squares
    /// has no solution.
    pub fn fit(ratio: f64, band: (f64, f64)) -> Option<ConstantQ> {
        let (lo, hi) = (2.0 * PI * band.0, 2.0 * PI * band.1);
        let log_spaced = |n: usize, k: usize| lo * (hi / lo).powf(k as f64 / (n - 1) as f64);
        let omega: [f64; MECHANISMS] = std::array::from_fn(|l| log_spaced(MECHANISMS, l));
        // Im - 2 xi Re = 0 at each frequency is linear in the weights:
        // sum_l Y_l (w_l w + 2 xi w_l^2) / (w_l^2 + w^2) = 2 xi.
        let fits = 2 * MECHANISMS - 1;
        let a = nalgebra::DMatrix::from_fn(fits, MECHANISMS, |k, l| {
            let (w, wl) = (log_spaced(fits, k), omega[l]);
            (wl * w + 2.0 * ratio * wl * wl) / (wl * wl + w * w)
        });
        let b = nalgebra::DVector::from_element(fits, 2.0 * ratio);
        // (Bands at the ends of the floating-point range make no numbers;
        // the decomposition is bounded in its iterations either way.)
        if !(a.iter().all(|x| x.is_finite()) && omega.iter().all(|w| w.is_finite() && *w > 0.0)) {
            return None;
        }
        let y = nalgebra::SVD::try_new(a, true, true, f64::EPSILON, 1000)?.solve(&b, 1e-14).ok()?;
        let weight: [f64; MECHANISMS] = std::array::from_fn(|l| y[l]);
        let mut q = ConstantQ { ratio, band, omega, weight, unrelaxed: 1.0 };
        let middle = (band.0 * band.1).sqrt();
        q.unrelaxed = 1.0 / q.relative_modulus(middle).0;
        weight.iter().all(|y| y.is_finite()).then_some(q)
    }

    /// `M / M_U` at `f` (Hz): (real, imaginary).
    fn relative_modulus(&self, f: f64) -> (f64, f64) {
        let w = 2.0 * PI * f;
        let (mut re, mut im) = (1.0, 0.0);
        for (&wl, &y) in self.omega.iter().zip(&self.weight) {
            let d = wl * wl + w * w;
            re -= y * wl * wl / d;
            im += y * wl * w / d;
        }
        (re, im)
    }

    /// The spring's modulus at `f` (Hz) over the declared one: (real,
    /// imaginary); real 1 at the band's middle.
    pub fn modulus(&self, f: f64) -> (f64, f64) {
        let (re, im) = self.relative_modulus(f);
        (self.unrelaxed * re, self.unrelaxed * im)
    }

    /// The damping ratio the fit gives at `f` (Hz): `Im M / (2 Re M)`.
    pub fn ratio_of_fit(&self, f: f64) -> f64 {
        let (re, im) = self.relative_modulus(f);
        0.5 * im / re
    }

    /// The fit's largest relative deviation from the ratio over the band.
    pub fn worst_deviation(&self) -> f64 {
        let (lo, hi) = self.band;
        (0..=60).map(|k| lo * (hi / lo).powf(k as f64 / 60.0)).map(|f| (self.ratio_of_fit(f) / self.ratio - 1.0).abs()).fold(0.0, f64::max)
    }

    pub fn describe(&self) -> String {
        let f: Vec<String> = self.omega.iter().map(|w| format!("{:.4}", w / (2.0 * PI))).collect();
        let y: Vec<String> = self.weight.iter().map(|y| format!("{y:.5}")).collect();
        let at: Vec<String> =
            [0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0].iter().map(|&f| format!("{:.4} at {f} Hz", self.ratio_of_fit(f))).collect();
        format!(
            "frequency-independent, ratio {} over {} to {} Hz: {MECHANISMS} relaxation mechanisms at {} Hz, weights {}, within {:.2} % of the ratio across the band; unrelaxed stiffness {:.5} x the declared (the declared modulus at {:.4} Hz); damping ratio {}",
            self.ratio,
            self.band.0,
            self.band.1,
            f.join(", "),
            y.join(", "),
            100.0 * self.worst_deviation(),
            self.unrelaxed,
            (self.band.0 * self.band.1).sqrt(),
            at.join(", ")
        )
    }
}

/// A material's declared damping.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Damping {
    Rayleigh(Rayleigh),
    Constant(ConstantQ),
}

impl Damping {
    /// The ratio declared at `f` (Hz): Rayleigh's, or the constant one
    /// within its band.
    pub fn ratio(&self, f: f64) -> f64 {
        match self {
            Damping::Rayleigh(r) => r.ratio(f),
            Damping::Constant(q) => q.ratio,
        }
    }
    pub fn rayleigh(&self) -> Option<Rayleigh> {
        match self {
            Damping::Rayleigh(r) => Some(*r),
            Damping::Constant(_) => None,
        }
    }
    pub fn constant(&self) -> Option<ConstantQ> {
        match self {
            Damping::Constant(q) => Some(*q),
            Damping::Rayleigh(_) => None,
        }
    }
    pub fn describe(&self) -> String {
        match self {
            Damping::Rayleigh(r) => r.describe(),
            Damping::Constant(q) => q.describe(),
        }
    }
}
