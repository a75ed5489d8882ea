// Writes a synthetic ground-motion record in the PEER NGA .AT2 format
// (acceleration in g, 4 header lines, then 5 samples a line): the default
// input of layer_on_rock.dem. Synthetic, never a copied record: 60
// sinusoids log-spaced from f_low to f_high with pseudo-random phases
// (Park-Miller minimal standard generator, seed `seed`), under a
// Saragoni-Hart envelope t^2 exp(-t / t_decay) that starts and ends at
// rest, scaled to the peak `pga` (g).
//
//   demwave script scripts/site/make_synthetic_at2.rhai -- duration=12 file=site/synthetic.AT2
//
// writes out/site/synthetic.AT2 (the shipped scripts/site/synthetic.AT2 is
// this script's output with the defaults; tests/site_response.rs checks it).

// A number from the command line (ARGS holds numbers as they were written).
fn number(v) { if type_of(v) == "i64" { v.to_float() } else { v } }

let duration = if "duration" in ARGS { number(ARGS.duration) } else { 12.0 };
let dt = if "dt" in ARGS { number(ARGS.dt) } else { 0.005 };
let f_low = 0.5;
let f_high = 30.0;
let pga = if "pga" in ARGS { number(ARGS.pga) } else { 0.1 };
let seed = if "seed" in ARGS { ARGS.seed } else { 20261217 };
let file = if "file" in ARGS { ARGS.file } else { "site/synthetic.AT2" };

let state = seed % 2147483647;
fn next(state) { (state * 48271) % 2147483647 }

let n_waves = 60;
let freqs = [];
let phases = [];
for k in 0..n_waves {
    freqs.push(f_low * (f_high / f_low) ** (k.to_float() / (n_waves - 1).to_float()));
    state = next(state);
    phases.push(2.0 * PI() * state.to_float() / 2147483647.0);
}

let n = (duration / dt).round().to_int() + 1;
// The envelope peaks at 2 t_decay: a quarter of the record.
let t_decay = duration / 8.0;
let acc = [];
let peak = 0.0;
for i in 0..n {
    let t = i.to_float() * dt;
    let s = 0.0;
    for k in 0..n_waves {
        s += sin(2.0 * PI() * freqs[k] * t + phases[k]);
    }
    let env = (t / t_decay) ** 2.0 * exp(-t / t_decay);
    let a = s * env;
    acc.push(a);
    if abs(a) > peak { peak = abs(a); }
}

let text = "PEER NGA STRONG MOTION DATABASE RECORD (format only)\n";
text += "SYNTHETIC RECORD made by demwave scripts/site/make_synthetic_at2.rhai, seed " + seed + "\n";
text += "ACCELERATION TIME SERIES IN UNITS OF G\n";
text += "NPTS= " + n + ", DT= " + dt + " SEC\n";
let line = "";
for i in 0..n {
    let v = acc[i] / peak * pga;
    // Seven significant digits, in E notation as the NGA files have them.
    let e = if v == 0.0 { 0 } else { floor(log(abs(v))).to_int() };
    let m = (v / 10.0 ** e.to_float() * 1000000.0).round() / 1000000.0;
    line += "  " + m + "E" + e;
    if i % 5 == 4 || i == n - 1 {
        text += line + "\n";
        line = "";
    }
}
save_text(file, text);
print("wrote out/" + file + ": " + n + " samples every " + dt + " s, peak " + pga + " g");
