//! The tunnel scene, scaled (physics.md §7): a vertically incident SV
//! pulse from a viscous input base through a bonded Pattern C ground with
//! a circular tunnel, against the same ground without the tunnel.

mod common;
use common::*;

fn tunnel() -> std::path::PathBuf {
    root().join("scripts/paper/tunnel.dem")
}

/// 60 m x 60 m, tunnel radius 5 m, pulse 0.05 s, 0.15 s.
const SMALL: &[&str] = &["width=60", "height=60", "tunnel_r=5", "T=0.05", "duration=0.15"];

#[test]
fn the_tunnel_stays_stable_and_casts_a_shadow_on_the_surface_above_it() {
    let with = run_with(&tunnel(), SMALL, &[]);
    let without = run_with(&tunnel(), SMALL, &["hole_r=0.01"]);
    let peak = |o: &demwave::plan::run::Outcome, name: &str| peak_in(&o.recorder, name, 0.0, 0.15);
    let mut line = String::new();
    for name in ["P1.vx", "P2.vx", "free_surface.vx"] {
        let ((a, ta), (b, tb)) = (peak(&with, name), peak(&without, name));
        line += &format!("{name}: tunnel {a:.4} m/s at {ta:.4} s, no tunnel {b:.4} at {tb:.4}; ");
    }
    eprintln!("{line}disks {} / {}", with.world.disks.len(), without.world.disks.len());
    for o in [&with, &without] {
        assert!(o.recorder.cols.iter().all(|c| c.iter().all(|v| v.is_finite())));
        let d = &o.world.disks;
        let v_max = (0..d.len()).map(|k| d.vx[k].hypot(d.vy[k])).fold(0.0, f64::max);
        // Bounded by the input: twice the incident peak (M = 0.5 m/s) at most.
        assert!(v_max < 1.0, "a disk moves at {v_max} m/s");
    }
    // Above the tunnel the surface moves clearly less than without it
    // (measured 0.377 against 0.510 m/s, 26 % less).
    let (shadow, open) = (peak(&with, "free_surface.vx").0, peak(&without, "free_surface.vx").0);
    assert!(shadow < 0.85 * open, "surface above the tunnel {shadow}, without the tunnel {open}");
    // The crown is shielded too (measured 0.311 against 0.351, 11 % less).
    let (crown, free) = (peak(&with, "P2.vx").0, peak(&without, "P2.vx").0);
    assert!(crown < 0.95 * free, "crown {crown}, same point without the tunnel {free}");
}
