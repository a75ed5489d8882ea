//! The accuracy study's verification-scene cases (issue 17, item 5), at
//! the scaled sizes of `--quick`: every kind's figure and time against the
//! scene's own reference.

// For its own, empty speeds cache (tests/common/mod.rs).
mod common;

use demwave::study::{scenes, Bound};

#[test]
fn the_study_ranks_the_kinds_on_the_box_lamb_and_the_tunnel() {
    let points = scenes::sweep(true, &mut |p| eprintln!("{}", p.line())).unwrap();
    let fig = |case: &str, b: Bound| points.iter().find(|p| p.case == case && p.boundary == b).map(|p| p.reflection_ratio).unwrap();
    let time = |case: &str, b: Bound| points.iter().find(|p| p.case == case && p.boundary == b).map(|p| p.wall_seconds).unwrap();
    assert_eq!(points.len(), 8 + 4 + 5 + 6 + 4);
    // The box: as tests/point_source_box.rs (layers 15.2, 12.6, 5.4 %;
    // dashpots 32-43 %; fixed 231 %).
    assert!(fig("box", Bound::Layer(4)) < fig("box", Bound::Layer(2)) && fig("box", Bound::Layer(2)) < 0.4 * fig("box", Bound::Measured));
    assert!(fig("box", Bound::Measured) < fig("box", Bound::Viscous) && fig("box", Bound::Fixed) > 1.5);
    // Under a free surface (tests/point_source_box.rs: dashpots 34.8 %,
    // layers 21.7, 14.9, 5.7 %, over the ring and the surface monitors).
    let surface = |b: Bound| fig("box_surface", b);
    assert!(surface(Bound::Layer(4)) < surface(Bound::Layer(2)) && surface(Bound::Layer(2)) < 0.5 * surface(Bound::Measured));
    // On the lattice, which does not scatter (tests/point_source_box.rs:
    // layers 1.35 and 0.13 % one and two wavelengths wide, dashpots 25.8 %).
    let lattice = |b: Bound| fig("box_lattice", b);
    assert!(
        lattice(Bound::Layer(4)) < 0.01 && lattice(Bound::Layer(4)) < 0.3 * lattice(Bound::Layer(2)),
        "lattice {}",
        lattice(Bound::Layer(4))
    );
    assert!(lattice(Bound::Measured) > 10.0 * lattice(Bound::Layer(2)));
    // Lamb (uy and vy): the layer one Rayleigh wavelength wide beats the
    // viscous-spring sides, which beat the dashpots.
    assert!(
        fig("lamb", Bound::Layer(2)) < fig("lamb", Bound::ViscousSpring) && fig("lamb", Bound::ViscousSpring) < fig("lamb", Bound::Viscous)
    );
    // lamb.dem's default, the shifted layer closed by springs (27.9 m
    // wide here), holds the load's slow field too (measured 1.28 % against
    // the plain 20 m layer's 13.7 %).
    assert!(fig("lamb", Bound::ShiftedLayer) < 0.4 * fig("lamb", Bound::Layer(2)));
    // The tunnel: its shipped layer on the scattered field within 2 %
    // (measured 1.53 %), under half the free-field sides' (4.41 %); a layer
    // on the whole motion or dashpots absorb the free field.
    let (layer, ff) = (fig("tunnel", Bound::FreeFieldLayer), fig("tunnel", Bound::FreeField));
    assert!(layer < 0.02 && layer < 0.5 * ff && ff < 0.055, "tunnel: layer {layer}, free-field sides {ff}");
    assert!(fig("tunnel", Bound::Layer(2)) > 0.25 && fig("tunnel", Bound::Viscous) > 0.4);
    // What the layer costs: more disks, more time.
    assert!(time("box", Bound::Layer(2)) > time("box", Bound::Measured));
}
