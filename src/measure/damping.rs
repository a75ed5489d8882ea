//! The damping ratio of a damped pack or layer, measured on its strip: a
//! shear pulse's spectrum at the two slabs gives the complex wave number
//! at each frequency, and the ratio is read from its phase.

use std::f64::consts::PI;

use super::strip::{run_strip, Polarisation, Strip};
use crate::scene::Scene;

/// The damping strip: its drive three times the speeds' pulse, so that its
/// band reaches the low frequencies a site responds at, and three times
/// as long, so that the far end's reflection comes back after the windows
/// (which must hold the slow mechanisms' tail: windows two periods long
/// measured 0.025 at 2.4 Hz for a frequency-independent 0.030).
const DAMPING_STRIP: Strip = Strip { strip_diameters: 240.0, pulse_diameters: 60.0, damped: true };

/// The frequencies measured, times the drive's `1 / period` (its raised
/// cosine's spectrum falls to zero at 2 / period). Above `1 / period` a
/// random pack's scattering adds to the loss: at 1.5 / period (14 Hz on
/// the site's soil, 14 m wavelengths) Pattern B measured 0.041 for a
/// declared 0.030, the lattice 0.0296.
const AT: [f64; 3] = [0.25, 0.5, 1.0];

/// A layer's damping ratio measured at a few frequencies, beside what its
/// material declares there.
#[derive(Clone, Debug, PartialEq)]
pub struct MeasuredDamping {
    pub name: String,
    /// (frequency in Hz, measured ratio, declared ratio).
    pub points: Vec<(f64, f64, f64)>,
}

/// The damping ratio of pack `pack` made of `material` throughout (none if
/// the material is elastic), named `name`; `cs` its elastic shear speed
/// (to unwrap the phase). Between the slabs, `x` apart, the shear motion's
/// spectrum changes by `exp(-i k x)`, `k = kr - i ki`; a material of
/// complex modulus `G (1 + 2 i xi)` has `ki / kr = tan(atan(2 xi) / 2)`,
/// so `xi = tan(2 atan(ki / kr)) / 2`. Each slab's record is taken over
/// the same window about its arrival (from half a period before it to
/// four after, a cosine taper of half a period at each end), before the
/// far end's reflection.
pub fn layer_damping(scene: &Scene, pack: usize, material: usize, name: &str, cs: f64) -> Result<Option<MeasuredDamping>, String> {
    let Some(declared) = scene.materials[material].damping else { return Ok(None) };
    let mut s = scene.clone();
    s.packs[pack].material = material;
    s.regions.clear();
    let run = run_strip(&s, pack, Polarisation::S, DAMPING_STRIP)?;
    let r = &run.outcome.recorder;
    let gap = run.probes[1] - run.probes[0];
    let period = run.period;
    let spectrum = |slab: usize, f: f64| -> (f64, f64) {
        let arrival = run.probes[slab] / cs;
        let (t0, t1) = (arrival - 0.5 * period, arrival + 4.0 * period);
        let w = 2.0 * PI * f;
        let (mut re, mut im) = (0.0, 0.0);
        for (t, v) in r.t.iter().zip(&r.cols[slab]) {
            if *t < t0 || *t > t1 {
                continue;
            }
            let edge = ((t - t0).min(t1 - t) / (0.5 * period)).min(1.0);
            let taper = 0.5 - 0.5 * (PI * edge).cos();
            re += taper * v * (w * (t - arrival)).cos();
            im -= taper * v * (w * (t - arrival)).sin();
        }
        (re, im)
    };
    let mut points = Vec::new();
    for a in AT {
        let f = a / period;
        let w = 2.0 * PI * f;
        let ((ar, ai), (br, bi)) = (spectrum(0, f), spectrum(1, f));
        // H = B / A, with each spectrum taken about its own arrival: the
        // phase left is -(kr x - w x / cs), small.
        let den = ar * ar + ai * ai;
        let (hr, hi) = ((br * ar + bi * ai) / den, (bi * ar - br * ai) / den);
        let kr = (w * gap / cs - hi.atan2(hr)) / gap;
        let ki = -(hr * hr + hi * hi).sqrt().ln() / gap;
        let xi = 0.5 * (2.0 * (ki / kr).atan()).tan();
        points.push((f, xi, declared.ratio(f)));
    }
    Ok(Some(MeasuredDamping { name: name.to_string(), points }))
}
