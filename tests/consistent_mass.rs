//! The consistent-mass viscous boundary against the paper's lumped one, and
//! the study's reflection measure itself (a fixed end must reflect all).
//! Reflection = peak of (bounded bar - bar twice as long) at 3/4 length over
//! the incident peak, Pattern A, 25 disks per wavelength. And at every
//! resolution of the accuracy study's grid, against a 1D chain with a
//! half-mass end written here (not demwave), measured the same way.

// For its own, empty speeds cache (tests/common/mod.rs).
mod common;

use demwave::study::{measure, Bound};

fn reflection(b: Bound) -> f64 {
    let p = measure("bar", "A", 1.0, 25.0, 0.8, b).unwrap_or_else(|e| panic!("{e}"));
    eprintln!(
        "{:<24} reflection {:.4e}, arrival error {:.2e}, peak error {:.2e}",
        b.name(),
        p.reflection_ratio,
        p.arrival_error,
        p.peak_error
    );
    assert!(p.arrival_error < 0.01 && p.peak_error < 0.01, "{}: the incident wave itself is off", b.name());
    p.reflection_ratio
}

#[test]
fn consistent_mass_cuts_the_reflection_of_a_lumped_boundary_disk() {
    let fixed = reflection(Bound::Fixed);
    let lumped = reflection(Bound::Viscous);
    let consistent = reflection(Bound::ConsistentMass);
    // A fixed end returns the whole pulse (the measure sees reflection).
    assert!((fixed - 1.0).abs() < 0.05, "fixed end: {fixed}");
    // The figures: about 4 % lumped, about 0.3 % consistent (1D chain, 20 per wavelength).
    assert!((0.02..0.05).contains(&lumped), "lumped boundary: {lumped}");
    assert!(consistent < 0.005, "consistent-mass boundary: {consistent}");
    assert!(consistent < lumped / 5.0, "consistent {consistent} vs lumped {lumped}");
}

/// The reflection of a 1D chain (spacing 0.5 m, wave speed 1000 m/s) whose
/// end mass is `end_mass` times the others' and carries the chain's own
/// impedance as a dashpot, for the study's raised-cosine pulse of
/// `n_lambda` masses per wavelength, driven at the first mass; measured as
/// the study measures the bar: the peak of (bounded chain - chain twice as
/// long) at 3/4 of the length, over the incident peak there; central
/// differences at `dt`, the dashpot taken at the step's mean velocity.
fn chain_reflection(n_lambda: f64, end_mass: f64, dt: f64) -> f64 {
    let (d, cp, m, peak) = (0.5, 1000.0, 1.0, 0.5);
    let k = m * (cp / d) * (cp / d);
    let wavelength = n_lambda * d;
    let len = (4.0 * wavelength).max(40.0);
    let t_pulse = n_lambda * 0.5 / cp;
    let duration = 3.0 * len / cp;
    let steps = (duration / dt).ceil() as usize;
    let probe = ((0.75 * len - 0.5 * d) / d).round() as usize;
    let pulse = |t: f64| if t <= t_pulse { 0.5 * peak * (1.0 - (2.0 * std::f64::consts::PI * t / t_pulse).cos()) } else { 0.0 };
    let run = |n: usize, bounded: bool| -> Vec<f64> {
        let (mut u, mut v) = (vec![0.0; n], vec![0.0; n]);
        let mut masses = vec![m; n];
        if bounded {
            masses[n - 1] = end_mass * m;
        }
        let c = (k * m).sqrt();
        let mut out = Vec::with_capacity(steps);
        for s in 0..steps {
            let t = (s + 1) as f64 * dt;
            for i in 1..n {
                let left = k * (u[i - 1] - u[i]);
                let right = if i + 1 < n { k * (u[i + 1] - u[i]) } else { 0.0 };
                let f = left + right;
                if bounded && i == n - 1 {
                    // The dashpot at the step's mean velocity.
                    let a = c * dt / (2.0 * masses[i]);
                    v[i] = ((1.0 - a) * v[i] + dt * f / masses[i]) / (1.0 + a);
                } else {
                    v[i] += dt * f / masses[i];
                }
            }
            v[0] = pulse(t);
            for i in 0..n {
                u[i] += dt * v[i];
            }
            out.push(v[probe]);
        }
        out
    };
    let n = (len / d).round() as usize;
    let (bounded, reference) = (run(n, true), run(2 * n, false));
    let incident = reference.iter().map(|x| x.abs()).fold(0.0, f64::max);
    let reflected = bounded.iter().zip(&reference).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    reflected / incident
}

#[test]
fn consistent_mass_matches_a_half_mass_chain_at_every_resolution() {
    // The accuracy study's resolutions (disks per wavelength).
    // The bar's step (0.8 of its critical step, which its rotations set at
    // half the chain's own d / cp), so both have the same time
    // discretisation; the chain at a tenth of it too, for comparison.
    let scene = demwave::load_scene(
        &std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scripts/paper/bar_lf_rv.dem"),
        &["length=40", "height=2"],
    )
    .unwrap();
    let dt = demwave::compile(&scene).unwrap().dt;
    for n in [10.0, 20.0, 50.0, 100.0, 200.0, 400.0] {
        let p = measure("bar", "A", 1.0, n, 0.8, Bound::ConsistentMass).unwrap_or_else(|e| panic!("{e}"));
        let (half, lumped, fine) = (chain_reflection(n, 0.5, dt), chain_reflection(n, 1.0, dt), chain_reflection(n, 0.5, 0.1 * dt));
        let harmonic = (std::f64::consts::PI / (2.0 * n)).tan().powi(2);
        eprintln!(
            "{n:>4} per wavelength: demwave {:.4e}, half-mass chain {half:.4e} ({:+.1} %; at dt / 10 {fine:.4e}), lumped chain {lumped:.4e}; tan^2(pi / 2N) = {harmonic:.4e}",
            p.reflection_ratio,
            100.0 * (p.reflection_ratio / half - 1.0)
        );
        assert!((p.reflection_ratio / half - 1.0).abs() < 0.10, "{n} per wavelength: demwave {} vs the chain's {half}", p.reflection_ratio);
    }
}
