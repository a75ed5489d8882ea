//! Ground motions as data: the PEER NGA `.AT2` format, the quantity and
//! unit of a table, and the processing that turns either into the velocity
//! a boundary carries: units to SI, an optional zero-phase band-pass, exact
//! integration of the piecewise-linear acceleration, and a baseline
//! correction that brings the final velocity and displacement to zero.

use crate::scene::Motion;
use crate::signal::baseline::{self, Baseline};
use crate::signal::filter;
use crate::text::shorten;

/// What a table's second column is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DataQuantity {
    Acceleration,
    Velocity,
    Displacement,
}

impl DataQuantity {
    pub const NAMES: &'static [&'static str] = &["acceleration", "velocity", "displacement"];
    pub fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "acceleration" => DataQuantity::Acceleration,
            "velocity" => DataQuantity::Velocity,
            "displacement" => DataQuantity::Displacement,
            _ => return None,
        })
    }
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }
    /// The units a column of this quantity may be in, with their factors to SI.
    pub fn units(self) -> &'static [(&'static str, f64)] {
        match self {
            DataQuantity::Acceleration => &[("g", STANDARD_GRAVITY), ("m/s2", 1.0), ("cm/s2", 1e-2), ("gal", 1e-2), ("mm/s2", 1e-3)],
            DataQuantity::Velocity => &[("m/s", 1.0), ("cm/s", 1e-2), ("mm/s", 1e-3)],
            DataQuantity::Displacement => &[("m", 1.0), ("cm", 1e-2), ("mm", 1e-3)],
        }
    }
    /// The factor to SI of `unit`, or the units this quantity takes.
    pub fn factor(self, unit: &str) -> Result<f64, String> {
        self.units().iter().find(|(u, _)| *u == unit).map(|(_, f)| *f).ok_or_else(|| {
            let all: Vec<&str> = self.units().iter().map(|(u, _)| *u).collect();
            format!("`{unit}` is not a unit of {}: it takes {}", self.name(), all.join(", "))
        })
    }
    /// The quantity whose unit `unit` is, if any.
    pub fn of_unit(unit: &str) -> Option<Self> {
        [DataQuantity::Acceleration, DataQuantity::Velocity, DataQuantity::Displacement]
            .into_iter()
            .find(|q| q.units().iter().any(|(u, _)| *u == unit))
    }
}

/// 1 g (m/s2), as PEER's records are scaled.
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// Most samples a record or a table may hold, a table counted after its
/// resampling onto its smallest interval: 2^22 = 4 194 304 (70 minutes at
/// 1 kHz, nearly 6 hours at 200 Hz). Its processing (differentiation,
/// filter, baseline, integration) holds about ten arrays of that length and
/// a padded FFT: about 400 MB at the limit. Beyond it a header's NPTS or a
/// table's step is a mistake, refused before anything is allocated.
pub const MAX_SAMPLES: usize = 1 << 22;

/// How a motion's data are processed.
#[derive(Clone, Debug, PartialEq)]
pub struct Processing {
    pub quantity: DataQuantity,
    /// Factor to SI (the unit).
    pub unit: (String, f64),
    pub scale: f64,
    pub baseline: Baseline,
    /// Band-pass corners (Hz); either may be absent.
    pub filter: Option<(Option<f64>, Option<f64>)>,
    pub filter_order: u32,
}

/// An `.AT2` file's sample interval and samples (in g). The PEER NGA
/// format: three lines of text (the event, the units, ...), a fourth with
/// `NPTS=` and `DT=` (or, in the older form, the two numbers first), then
/// the samples, a few to a line.
pub fn parse_at2(text: &str) -> Result<(f64, Vec<f64>), String> {
    let lines: Vec<&str> = text.lines().collect();
    if lines.len() < 5 {
        return Err(format!("an AT2 record has 4 header lines and then its samples; this file has {} line(s)", lines.len()));
    }
    let header = lines[3];
    let (npts, dt) = npts_dt(header)?.ok_or_else(|| {
        format!(
            "line 4: `{}` does not give the sample count and interval (expected e.g. `NPTS=  4000, DT=   .0050 SEC`)",
            shorten(header.trim(), 80)
        )
    })?;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(format!("line 4: DT = {dt} s must be a positive time step"));
    }
    if !(2..=MAX_SAMPLES).contains(&npts) {
        return Err(format!("line 4: NPTS = {npts} must be between 2 and {MAX_SAMPLES} (the most samples a record may hold)"));
    }
    // Each sample takes two bytes at least (a digit and a separator): a
    // header that promises more than the file can hold allocates no more.
    let mut samples = Vec::with_capacity(npts.min(text.len() / 2));
    for (i, line) in lines.iter().enumerate().skip(4) {
        for word in line.split(|c: char| c.is_whitespace() || c == ',').filter(|w| !w.is_empty()) {
            let v = parse_fortran(word).ok_or_else(|| format!("line {}: `{}` is not a number", i + 1, shorten(word, 40)))?;
            if !v.is_finite() {
                return Err(format!("line {}: `{}` is not finite", i + 1, shorten(word, 40)));
            }
            if samples.len() == npts {
                return Err(format!("line {}: more samples than NPTS = {npts} in the header", i + 1));
            }
            samples.push(v);
        }
    }
    if samples.len() < npts {
        return Err(format!("the header gives NPTS = {npts}, the file holds {} samples", samples.len()));
    }
    Ok((dt, samples))
}

/// A number as Fortran writes it (`.123E-02`, `1.0D+00`).
fn parse_fortran(word: &str) -> Option<f64> {
    word.parse::<f64>().ok().or_else(|| word.replace(['D', 'd'], "E").parse::<f64>().ok())
}

/// `NPTS=  4000, DT=   .0050 SEC` in any order and case, or two numbers
/// leading the line (`4000   .0050   NPTS, DT`). A header that names
/// either twice is an error: which of the two is meant cannot be told.
fn npts_dt(line: &str) -> Result<Option<(usize, f64)>, String> {
    let upper = line.to_ascii_uppercase();
    for key in ["NPTS", "DT"] {
        if upper.matches(key).count() > 1 {
            return Err(format!("line 4: `{}` names {key} more than once", shorten(line.trim(), 80)));
        }
    }
    Ok(npts_dt_once(line, &upper))
}

fn npts_dt_once(line: &str, upper: &str) -> Option<(usize, f64)> {
    let after = |key: &str| -> Option<&str> {
        let at = upper.find(key)? + key.len();
        let rest = line[at..].trim_start_matches(|c: char| c == '=' || c == ':' || c.is_whitespace());
        rest.split(|c: char| c.is_whitespace() || c == ',').next()
    };
    if let (Some(n), Some(d)) = (after("NPTS"), after("DT")) {
        if let (Ok(n), Some(d)) = (n.parse::<usize>(), parse_fortran(d)) {
            return Some((n, d));
        }
    }
    let mut words = line.split(|c: char| c.is_whitespace() || c == ',').filter(|w| !w.is_empty());
    let n = words.next()?.parse::<f64>().ok()?;
    let d = parse_fortran(words.next()?)?;
    (n.fract() == 0.0 && (0.0..1e12).contains(&n)).then_some((n as usize, d))
}

/// Uniform samples from a table whose times need not be uniform: linear
/// interpolation onto its smallest interval, from its first time (which
/// becomes t = 0; a table starting later is shifted back by `delay`
/// instead, by the caller).
pub fn uniform(t: &[f64], v: &[f64]) -> Result<(f64, Vec<f64>), String> {
    let h = t.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
    let n = ((t[t.len() - 1] - t[0]) / h).round() + 1.0;
    if n.is_nan() || n > MAX_SAMPLES as f64 {
        return Err(format!(
            "resampling its smallest time interval ({h:e} s) over the table would take {n:e} samples, over {MAX_SAMPLES} (the most a table may hold)"
        ));
    }
    let n = n as usize;
    // The interval that spans the table exactly in those samples.
    let h = (t[t.len() - 1] - t[0]) / (n - 1) as f64;
    let mut out = Vec::with_capacity(n);
    let mut k = 1;
    for s in 0..n {
        let ts = t[0] + s as f64 * h;
        while k < t.len() - 1 && t[k] < ts {
            k += 1;
        }
        let a = ((ts - t[k - 1]) / (t[k] - t[k - 1])).clamp(0.0, 1.0);
        out.push(v[k - 1] * (1.0 - a) + v[k] * a);
    }
    Ok((h, out))
}

/// The motion of samples `data` (every `h` seconds from t = 0) processed by `p`.
pub fn process(data: &[f64], h: f64, p: &Processing) -> Result<Motion, String> {
    let factor = p.unit.1 * p.scale;
    let si: Vec<f64> = data.iter().map(|x| x * factor).collect();
    if let Some(k) = si.iter().position(|x| !x.is_finite()) {
        return Err(format!("sample {} ({:e}) times its unit and scale ({factor:e}) is not finite in SI units", k + 1, data[k]));
    }
    let mut note = format!("{} samples every {h} s, {} in {}", si.len(), p.quantity.name(), p.unit.0);
    if p.scale != 1.0 {
        note.push_str(&format!(" times {}", p.scale));
    }
    // Everything becomes an acceleration first: the filter and the baseline
    // act on it, and the velocity and displacement follow exactly.
    let mut acc = match p.quantity {
        DataQuantity::Acceleration => si,
        DataQuantity::Velocity => differentiate(&si, h),
        DataQuantity::Displacement => differentiate(&differentiate(&si, h), h),
    };
    if p.quantity != DataQuantity::Acceleration {
        note.push_str(", differentiated to acceleration (central differences)");
    }
    if let Some((low, high)) = p.filter {
        check_band(low, high, acc.len(), h)?;
        let before = peak_abs(&acc);
        acc = filter::bandpass(&acc, h, low, high, p.filter_order);
        let after = peak_abs(&acc);
        if before > 0.0 && (after.is_nan() || after <= 1e-9 * before) {
            return Err(format!(
                "the band-pass removes the record: its peak acceleration falls from {before:e} to {after:e} m/s2 (widen the band)"
            ));
        }
        let f = |c: Option<f64>| c.map(|c| format!("{c} Hz")).unwrap_or_else(|| "-".into());
        note.push_str(&format!(", band-pass {} to {} (zero-phase Butterworth, order {})", f(low), f(high), p.filter_order));
    }
    let (integrated, correction) = baseline::correct(&acc, h, p.baseline);
    // Every sample, not a maximum: `f64::max` passes over a NaN.
    if [&acc, &integrated.acc, &integrated.vel, &integrated.disp].iter().any(|x| x.iter().any(|v| !v.is_finite())) {
        return Err(format!(
            "the integrated motion is not finite ({} samples every {h:e} s, scaled by {factor:e}): the samples, the interval or the scale are out of range",
            data.len()
        ));
    }
    let (pv, pd) = (peak_abs(&integrated.vel), peak_abs(&integrated.disp));
    match p.baseline {
        Baseline::None => note.push_str(&format!(
            ", no baseline correction: final velocity {:.4e} m/s, displacement {:.4e} m",
            integrated.vel.last().unwrap(),
            integrated.disp.last().unwrap()
        )),
        b => note.push_str(&format!(
            ", {} baseline: final velocity {:.4e} m/s and displacement {:.4e} m brought to zero (peaks after: {pv:.4e} m/s, {pd:.4e} m)",
            if b == Baseline::Linear { "linear" } else { "quadratic" },
            correction.final_velocity_before,
            correction.final_displacement_before
        )),
    }
    Ok(Motion { h, acc: integrated.acc, vel: integrated.vel, disp: integrated.disp, note })
}

/// The largest |value| of `x` (a NaN is passed over).
pub(super) fn peak_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

/// A band-pass that keeps something of a record of `n` samples every `h`
/// seconds: its low corner below the Nyquist frequency, its high corner
/// above the lowest frequency the record resolves (one over its length),
/// and, with both, one of the record's frequencies (multiples of that)
/// between them.
fn check_band(low: Option<f64>, high: Option<f64>, n: usize, h: f64) -> Result<(), String> {
    let nyquist = 0.5 / h;
    let df = 1.0 / (n as f64 * h);
    if let Some(fl) = low.filter(|&fl| fl >= nyquist) {
        return Err(format!(
            "the filter's low corner ({fl} Hz) is at or above the record's Nyquist frequency ({nyquist} Hz, samples every {h} s): it removes the whole record"
        ));
    }
    if let Some(fh) = high.filter(|&fh| fh < df) {
        return Err(format!(
            "the filter's high corner ({fh} Hz) is below the lowest frequency the record resolves ({df:e} Hz, one over its {:e} s): it removes the whole record",
            n as f64 * h
        ));
    }
    if let (Some(fl), Some(fh)) = (low, high) {
        if (fh / df).floor() < (fl / df).ceil() {
            return Err(format!(
                "the filter's band ({fl} Hz to {fh} Hz) holds none of the record's frequencies (multiples of {df:e} Hz): it removes the whole record"
            ));
        }
    }
    Ok(())
}

/// Central differences; before t = 0 the ground is at rest (value 0),
/// and the last sample takes a backward difference.
fn differentiate(x: &[f64], h: f64) -> Vec<f64> {
    let n = x.len();
    let at = |k: isize| if k < 0 { 0.0 } else { x[k as usize] };
    let mut out: Vec<f64> = (0..n - 1).map(|k| (at(k as isize + 1) - at(k as isize - 1)) / (2.0 * h)).collect();
    out.push((x[n - 1] - x[n - 2]) / h);
    out
}
