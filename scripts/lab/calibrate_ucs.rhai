// The bonds' strengths for a rock's uniaxial strength (docs/fracture.md):
// runs of ucs.dem, the tensile strength scaled each time by the target
// over the strength measured (the shear strength kept `ratio` times it),
// until the sample's strength is within `tolerance` of the target.
//
//   demwave script scripts/lab/calibrate_ucs.rhai -- target=20e6
//   demwave script scripts/lab/calibrate_ucs.rhai -- target=20e6 r_min=0.03 seed=2
//
// A bonded sample whose bonds all carry more by one factor fails at that
// factor times the stress (its contacts' friction aside), so the scaling
// lands in a few runs.

let target = ARGS.target ?? 5.0e6;       // Pa
let ratio = ARGS.ratio ?? 2.0;           // shear over tensile strength
let tolerance = ARGS.tolerance ?? 0.01;
let most = ARGS.runs ?? 6;
let s = scene("ucs.dem", #{r_min: ARGS.r_min ?? 0.04, seed: ARGS.seed ?? 1});
// The sample's size, as ucs.dem declares it.
let width = 2.0;
let height = 4.0;

let sigma_t = ARGS.start ?? 2.0e6;
let rows = [];
let found = ();
for k in 1..=most {
    let r = run(s.set("sigma_t", sigma_t).set("tau_c", ratio * sigma_t));
    let u = r.uniaxial(width, height);
    rows.push([k, sigma_t, ratio * sigma_t, u.strength, u.modulus, u.poisson]);
    print(`run ${k}: sigma_t = ${sigma_t / 1e6} MPa, tau_c = ${ratio * sigma_t / 1e6} MPa: strength ${u.strength / 1e6} MPa (target ${target / 1e6}), E ${u.modulus / 1e9} GPa`);
    if abs(u.strength / target - 1.0) < tolerance {
        found = sigma_t;
        break;
    }
    sigma_t *= target / u.strength;
}
save_csv("calibrate_ucs/runs.csv", ["run", "sigma_t", "tau_c", "strength", "modulus", "poisson"], rows);
if found == () {
    throw `no tensile strength within ${tolerance * 100.0} % of the target in ${most} runs (runs.csv)`;
}
print(`sigma_t = ${found} Pa, tau_c = ${ratio * found} Pa give a uniaxial strength within ${tolerance * 100.0} % of ${target} Pa`);
