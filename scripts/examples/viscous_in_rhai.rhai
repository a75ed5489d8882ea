// A viscous absorbing boundary (paper eq. 5) written in Rhai.
//
// Dashpot laws should go through `sim.set_dashpot`: demwave then applies
// the coefficients semi-implicitly in the integrator, stable for any beta,
// exactly as the built-in `viscous` boundary does. (A law written with
// `sim.add_force_x` each step is explicit: stable only while c dt / m < 2.)

fn setup(sim) {
    let beta_p = 1.0;
    let beta_s = 1.0;
    let rho = 2500.0;
    let cp = 1000.0;
    // The built-in default: sqrt((E_c / kappa + E_b / kappa_b) / rho).
    let cs = 1000.0;
    // c = beta rho c D for every disk of the right side.
    let cn = sim.r("right").map(|r| beta_p * rho * cp * 2.0 * r);
    let ct = sim.r("right").map(|r| beta_s * rho * cs * 2.0 * r);
    // The right side's normal is x: cx = cn, cy = ct.
    sim.set_dashpot("right", cn, ct);
    sim.log(`viscous boundary on ${sim.count("right")} disks`);
}

// The same law, explicit, every step: force = -c v. Fine for small c dt / m.
fn explicit_step(sim) {
    let v = sim.vx("right");
    let r = sim.r("right");
    let f = [];
    for i in 0..v.len() {
        f.push(-1.0 * 2500.0 * 1000.0 * 2.0 * r[i] * v[i]);
    }
    sim.add_force_x("right", f);
}

// An empty per-step callback: what a callback costs by itself.
fn nothing(sim) {}
