//! The consistent-mass viscous boundary against the paper's lumped one, and
//! the study's reflection measure itself (a fixed end must reflect all).
//! Reflection = peak of (bounded bar - bar twice as long) at 3/4 length over
//! the incident peak, Pattern A, 25 disks per wavelength.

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
