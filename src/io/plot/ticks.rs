//! Axis ranges and "nice" ticks: steps of 1, 2 or 5 x 10^k on a linear
//! axis; decades on a log axis (1-2-5 or 1..9 per decade on short spans).

/// Whether `v` can be placed on an axis (finite, and positive on a log one).
pub fn usable(v: f64, log: bool) -> bool {
    v.is_finite() && (!log || v > 0.0)
}

/// An axis range; `lo` and `hi` in log10 units on a log axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scale {
    pub log: bool,
    pub lo: f64,
    pub hi: f64,
    /// Whole-number data (run counts, say) on a linear axis: no fractional ticks.
    pub integer: bool,
}

impl Scale {
    /// The values' range with 4% margins; a flat range is opened up.
    pub fn fit(values: impl Iterator<Item = f64> + Clone, log: bool) -> Scale {
        let integer = !log && values.clone().all(|v| v.fract() == 0.0 && v.abs() < 1e15);
        let (lo, hi) =
            values.map(|v| if log { v.log10() } else { v }).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
        let (lo, hi) = if hi - lo > 1e-12 * lo.abs().max(hi.abs()) {
            (lo, hi)
        } else {
            let half = if log {
                0.5
            } else if lo == 0.0 {
                1.0
            } else {
                0.1 * lo.abs()
            };
            (lo - half, hi + half)
        };
        let m = 0.04 * (hi - lo);
        Scale { log, lo: lo - m, hi: hi + m, integer }
    }

    /// Where `v` falls, 0 at `lo` and 1 at `hi`.
    pub fn frac(&self, v: f64) -> f64 {
        let t = if self.log { v.log10() } else { v };
        (t - self.lo) / (self.hi - self.lo)
    }
}

/// Labelled ticks and, on log axes, unlabelled minor ones.
#[derive(Debug)]
pub struct Ticks {
    pub major: Vec<(f64, String)>,
    pub minor: Vec<f64>,
}

impl Ticks {
    pub fn of(s: &Scale) -> Ticks {
        if s.log {
            log_ticks(s.lo, s.hi)
        } else {
            linear_ticks(s.lo, s.hi, if s.integer { 1.0 } else { 0.0 })
        }
    }
}

/// The decimal exponent of `v` (1e-9 of slack for rounding).
fn exponent(v: f64) -> i32 {
    (v.abs().log10() + 1e-9).floor() as i32
}

/// `m` x 10^`e`, as close as f64 gets.
fn times_pow10(m: f64, e: i32) -> f64 {
    if e >= 0 {
        m * 10f64.powi(e)
    } else {
        m / 10f64.powi(-e)
    }
}

/// 1, 2 or 5 x 10^k, giving about five intervals over `span`.
fn nice_step(span: f64) -> f64 {
    let raw = span / 5.0;
    let e = raw.log10().floor() as i32;
    let m = raw / times_pow10(1.0, e);
    let n = if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    };
    times_pow10(n, e)
}

/// Ticks at multiples of a nice step, `min_step` at least.
fn linear_ticks(lo: f64, hi: f64, min_step: f64) -> Ticks {
    let step = nice_step(hi - lo).max(min_step);
    let (k0, k1) = ((lo / step - 1e-9).ceil(), (hi / step + 1e-9).floor());
    // A range of subnormal numbers, or one that overflows (-1e308 to
    // 1e308), has no step that divides it into a few ticks: its two ends
    // are its ticks.
    if !(step.is_normal() && k0.is_finite() && k1.is_finite() && (0.0..=1000.0).contains(&(k1 - k0))) {
        return Ticks { major: [lo, hi].iter().map(|&v| (v, format!("{v:.2e}"))).collect(), minor: Vec::new() };
    }
    let (k0, k1) = (k0 as i64, k1 as i64);
    let values: Vec<f64> = (k0..=k1).map(|k| k as f64 * step).collect();
    let max_abs = values.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    Ticks { major: values.iter().map(|&v| (v, linear_label(v, step, max_abs))).collect(), minor: Vec::new() }
}

/// Fixed point with as many decimals as the step needs; exponent form for
/// axes whose values reach 1e5 or stay below 1e-3.
fn linear_label(v: f64, step: f64, max_abs: f64) -> String {
    if v.abs() < step * 1e-6 {
        return "0".into();
    }
    let se = exponent(step);
    if !(1e-3..1e5).contains(&max_abs) {
        let d = (exponent(v) - se).max(0) as usize;
        format!("{v:.d$e}")
    } else {
        let d = (-se).max(0) as usize;
        format!("{v:.d$}")
    }
}

/// `0.001` to `10000` written out, `2e-5` and `1e6` beyond.
fn log_label(v: f64) -> String {
    let e = exponent(v);
    if (-3..=4).contains(&e) {
        let d = (-e).max(0) as usize;
        format!("{v:.d$}")
    } else {
        format!("{}e{e}", (v / times_pow10(1.0, e)).round())
    }
}

fn log_ticks(lo: f64, hi: f64) -> Ticks {
    let inside = |v: &f64| (lo - 1e-9..=hi + 1e-9).contains(&v.log10());
    let per_decade = |ms: &[f64]| -> Vec<f64> {
        (lo.floor() as i32..=hi.ceil() as i32).flat_map(|e| ms.iter().map(move |&m| times_pow10(m, e))).filter(inside).collect()
    };
    let decades = per_decade(&[1.0]);
    let (major, minor) = if decades.len() >= 3 {
        // At most ten labelled decades; the others become minor ticks.
        let stride = decades.len().div_ceil(10) as i32;
        let (major, skipped): (Vec<f64>, Vec<f64>) = decades.iter().partition(|&&v| exponent(v).rem_euclid(stride) == 0);
        (major, if stride == 1 { per_decade(&[2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]) } else { skipped })
    } else {
        let one_two_five = per_decade(&[1.0, 2.0, 5.0]);
        let all = per_decade(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
        if one_two_five.len() >= 3 {
            (one_two_five, per_decade(&[3.0, 4.0, 6.0, 7.0, 8.0, 9.0]))
        } else if all.len() >= 3 {
            (all, Vec::new())
        } else {
            // Well under a decade: linear ticks on the values themselves.
            let mut t = linear_ticks(10f64.powf(lo), 10f64.powf(hi), 0.0);
            t.major.retain(|(v, _)| *v > 0.0);
            return t;
        }
    };
    Ticks { major: major.into_iter().map(|v| (v, log_label(v))).collect(), minor }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lin(lo: f64, hi: f64) -> Scale {
        Scale { log: false, lo, hi, integer: false }
    }

    fn lg(lo: f64, hi: f64) -> Scale {
        Scale { log: true, lo, hi, integer: false }
    }

    fn labels(s: &Scale) -> Vec<String> {
        Ticks::of(s).major.into_iter().map(|(_, l)| l).collect()
    }

    #[test]
    fn linear_steps_are_one_two_five() {
        assert_eq!(labels(&lin(0.0, 1.0)), ["0", "0.2", "0.4", "0.6", "0.8", "1.0"]);
        assert_eq!(labels(&lin(-0.3, 9.7)), ["0", "2", "4", "6", "8"]);
        assert_eq!(labels(&lin(0.84, 5.16)), ["1", "2", "3", "4", "5"]);
        assert_eq!(labels(&lin(-12.0, 13.0)), ["-10", "-5", "0", "5", "10"]);
        assert_eq!(labels(&lin(0.0, 2e-4)), ["0", "5e-5", "1.0e-4", "1.5e-4", "2.0e-4"]);
        assert_eq!(labels(&lin(0.0, 3e5)), ["0", "5e4", "1.0e5", "1.5e5", "2.0e5", "2.5e5", "3.0e5"]);
    }

    #[test]
    fn log_ticks_at_decades() {
        let s = lg(-3.2, 1.1);
        assert_eq!(labels(&s), ["0.001", "0.01", "0.1", "1", "10"]);
        // 2..9 in each whole decade, and 7e-4, 8e-4, 9e-4 below the first.
        assert_eq!(Ticks::of(&s).minor.len(), 4 * 8 + 3);
        assert_eq!(labels(&lg(-7.0, -4.5)), ["1e-7", "1e-6", "1e-5"]);
        // Many decades: every other one labelled.
        assert_eq!(labels(&lg(-0.1, 10.1)), ["1", "100", "10000", "1e6", "1e8", "1e10"]);
        assert_eq!(labels(&lg(-6.1, 3.1)).len(), 10);
        // Short spans: 1-2-5, then 1..9, then linear.
        assert_eq!(labels(&lg(0.9, 2.4)), ["10", "20", "50", "100", "200"]);
        assert_eq!(labels(&lg(0.25, 0.75)), ["2", "3", "4", "5"]);
        assert_eq!(labels(&lg(20f64.log10(), 22f64.log10())), ["20.0", "20.5", "21.0", "21.5", "22.0"]);
    }

    #[test]
    fn degenerate_ranges_get_their_ends_as_ticks() {
        for (lo, hi) in [(0.0, 1e-310), (-1e308, 1e308), (-f64::MAX, f64::MAX)] {
            let t = linear_ticks(lo, hi, 0.0);
            assert!(t.major.len() <= 1001, "{lo} {hi}: {} ticks", t.major.len());
        }
    }

    #[test]
    fn fit_pads_and_opens_flat_ranges() {
        let s = Scale::fit([1.0, 5.0].into_iter(), false);
        assert!((s.lo - 0.84).abs() < 1e-12 && (s.hi - 5.16).abs() < 1e-12);
        let s = Scale::fit([0.5, 0.5].into_iter(), false);
        assert!(s.lo < 0.5 && s.hi > 0.5);
        let s = Scale::fit([100.0].into_iter(), true);
        assert!(s.lo < 2.0 && s.hi > 2.0 && (s.frac(100.0) - 0.5).abs() < 1e-12);
        // Run numbers: whole-number ticks only.
        let s = Scale::fit([1.0, 2.0, 3.0, 4.0].into_iter(), false);
        assert!(s.integer);
        assert_eq!(labels(&s), ["1", "2", "3", "4"]);
        assert_eq!(labels(&Scale::fit([1.0].into_iter(), false)), ["1"]);
        assert!(!Scale::fit([1.0, 2.5].into_iter(), false).integer);
        assert!(!Scale::fit([1.0, 2.0].into_iter(), true).integer);
        assert!(usable(1.0, true) && !usable(0.0, true) && usable(0.0, false) && !usable(f64::NAN, false));
    }
}
