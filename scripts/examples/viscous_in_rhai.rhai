// A viscous absorbing boundary (paper eq. 5) written in Rhai.
//
// Dashpot laws should go through `sim.set_dashpot`: demwave then applies
// the coefficients semi-implicitly in the integrator, stable for any beta,
// exactly as the built-in `viscous` boundary does. (A law written with
// `sim.add_force_x` each step is explicit: stable only while c dt / m < 2.)

// The coefficients come from the scene's params (`sim.param`), so
// `--set beta_p=...` works and the stdlib's ratio iteration can calibrate
// this boundary as it does the built-in one.
fn setup(sim) {
    let beta_p = sim.param("beta_p");
    let beta_s = sim.param("beta_s");
    let rho = sim.param("rho");
    let cp = sim.param("cp");
    // The built-in default cs = sqrt((E_c / kappa + E_b / kappa_b) / rho)
    // is cp here (kappa = 1).
    let cs = cp;
    // c = beta rho c D for every disk of the right side.
    let cn = sim.r("right").map(|r| beta_p * rho * cp * 2.0 * r);
    let ct = sim.r("right").map(|r| beta_s * rho * cs * 2.0 * r);
    // The right side's normal is x: cx = cn, cy = ct.
    sim.set_dashpot("right", cn, ct);
    sim.log(`viscous boundary on ${sim.count("right")} disks`);
}

// The same law, explicit, every step: force = -c v. Fine for small c dt / m.
fn explicit_step(sim) {
    let c = sim.param("beta_p") * sim.param("rho") * sim.param("cp") * 2.0;
    let v = sim.vx("right");
    let r = sim.r("right");
    let f = [];
    for i in 0..v.len() {
        f.push(-c * r[i] * v[i]);
    }
    sim.add_force_x("right", f);
}

// An empty per-step callback: what a callback costs by itself.
fn nothing(sim) {}
