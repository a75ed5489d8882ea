//! Energy conservation of an undamped bonded lattice, and boundedness of a
//! viscous boundary for any beta (foundation issue, point 4).

mod common;
use common::*;

const LATTICE: &str = r#"
# An undamped, free, bonded 20 x 20 lattice, kicked by a short force pulse.
param steps = 22100
material rock {
  density = 2500 kg/m3
  E_c = 1.25e9 Pa
  bond { E_b = 1.25e9 Pa }
}
pack block { pattern = A  box = (0, 0, 10 m, 10 m)  radius = 0.25 m }
group corner = box(0, 0, 2, 2)
wave kick = raised_cosine(2e5, 0.02 s)
load corner { x = kick  y = kick }
monitor E { record = kinetic, strain, energy }
run { dt = 1e-5 s  duration = steps * 1e-5 s }
"#;

#[test]
fn undamped_bonded_lattice_conserves_energy() {
    let dir = tmp_dir("energy");
    let path = write_scene(&dir, "lattice.dem", LATTICE);
    let o = run_scene(&path, &[]);
    let r = &o.recorder;
    assert!(r.t.len() > 20000, "only {} records", r.t.len());
    let e = col(r, "E.energy");
    let ke = col(r, "E.kinetic");
    // After the load has ended (t > 0.02 s) no work is done on the system.
    let after: Vec<f64> = r.t.iter().zip(e).filter(|(t, _)| **t > 0.021).map(|(_, e)| *e).collect();
    assert!(after.len() > 17000);
    let e0 = after[0];
    assert!(e0 > 0.0);
    let drift = after.iter().map(|x| (x - e0).abs()).fold(0.0, f64::max) / e0;
    eprintln!("energy drift over {} steps: {drift:.3e}", after.len());
    assert!(drift < 1e-3, "energy drift {drift:.3e} over {} steps", after.len());
    // Energy really moves between kinetic and strain (the test can fail).
    let kmax = ke.iter().cloned().fold(0.0, f64::max);
    let kmin = ke.iter().skip(3000).cloned().fold(f64::INFINITY, f64::min);
    assert!(kmax > 1.2 * kmin, "kinetic energy did not oscillate");
}

#[test]
fn viscous_boundary_is_bounded_for_any_beta() {
    for beta in ["0", "0.01", "1", "30", "1000", "10000"] {
        let o = run_with(&bar(), SMALL_BAR, &[&format!("beta_p={beta}")]);
        let v = col(&o.recorder, "P5.vx");
        let vmax = v.iter().map(|x| x.abs()).fold(0.0, f64::max);
        assert!(v.iter().all(|x| x.is_finite()));
        // Between a free end (2 M) and a fixed end (0), never beyond.
        assert!(vmax <= 2.0 * 0.5 * 1.02, "beta_p = {beta}: boundary peak {vmax}");
        let p4 = col(&o.recorder, "P4.vx").iter().map(|x| x.abs()).fold(0.0, f64::max);
        assert!(p4 <= 0.5 * 1.02 + 0.5, "beta_p = {beta}: P4 peak {p4}");
    }
    // Large beta approaches a fixed end.
    let stiff = run_with(&bar(), SMALL_BAR, &["beta_p=10000"]);
    let v = col(&stiff.recorder, "P5.vx").iter().map(|x| x.abs()).fold(0.0, f64::max);
    assert!(v < 0.01, "beta_p = 1e4 boundary disk peak {v}");
}
