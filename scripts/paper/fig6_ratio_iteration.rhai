// The paper's ratio-iteration study (sections 2.2-2.3; Figs. 6-8, 11-13).
//
//   demwave script scripts/paper/fig6_ratio_iteration.rhai                  # scaled (default)
//   demwave script scripts/paper/fig6_ratio_iteration.rhai -- length=1000 height=50 T=0.5 duration=2.0
//
// 1. Pattern B (lambda 1.5) from beta = 0.5 and from beta = 2.0 (Figs. 6-8),
//    with the paper's ratio iteration and the accelerated (secant) variant.
// 2. From beta = 1: Patterns A, B (lambda 1.5 and 2.0) and C (Fig. 13), and
//    for each the radius and peak velocity of every right-boundary disk
//    before and after calibration (Figs. 11-12), with the spread of peaks.
// Writes out/fig6/*.csv and prints a summary table.

import "ratio_iteration" as cal;

let a = ARGS;
let base = #{
    length: a.get("length") ?? 100,
    height: a.get("height") ?? 5,
    T: a.get("T") ?? 0.1,
    duration: a.get("duration") ?? 0.3,
};
let eps = a.get("eps") ?? 0.001;
let path = "bar_lf_rv.dem";
let m_in = 0.5;

fn with_param(m, k, v) { let n = m; n[k] = v; n }

fn trace_rows(trace) {
    let rows = [];
    for r in trace { rows.push([r.iteration, r.beta, r.m_out, r.m_in, r.ratio, r.seconds]); }
    rows
}

fn spread(peaks) {
    let lo = peaks[0]; let hi = peaks[0]; let sum = 0.0;
    for p in peaks { if p < lo { lo = p; } if p > hi { hi = p; } sum += p; }
    (hi - lo) / (sum / peaks.len())
}

let header = ["iteration", "beta", "m_out", "m_in", "ratio", "seconds"];
print("== Pattern B, lambda 1.5: from beta 0.5 and 2.0 ==");
let b15 = with_param(base, "pattern", "B");
for beta0 in [0.5, 2.0] {
    for method in ["ratio", "secant"] {
        let trace = if method == "ratio" {
            cal::ratio_iteration(path, b15, "beta_p", "P5.vx", m_in, beta0, eps, 30, false)
        } else {
            cal::secant_iteration(path, b15, "beta_p", "P5.vx", m_in, beta0, eps, 30, false)
        };
        let last = trace[trace.len() - 1];
        print(`from ${beta0} (${method}): ${trace.len()} runs, beta = ${last.beta}, M_out = ${last.m_out}`);
        save_csv(`fig6/trace_B15_from${beta0}_${method}.csv`, header, trace_rows(trace));
    }
}

print("== From beta = 1: Patterns A, B (1.5, 2.0), C ==");
let cases = [
    ["A", with_param(base, "pattern", "A")],
    ["B15", with_param(base, "pattern", "B")],
    ["B20", with_param(with_param(with_param(base, "pattern", "B"), "lambda", 2.0), "r_min", 0.1667)],
    ["C", with_param(base, "pattern", "C")],
];
for c in cases {
    let name = c[0];
    let p = c[1];
    let trace = cal::ratio_iteration(path, p, "beta_p", "P5.vx", m_in, 1.0, eps, 30, false);
    let last = trace[trace.len() - 1];
    save_csv(`fig6/trace_${name}.csv`, header, trace_rows(trace));
    let before = run(scene(path, with_param(p, "beta_p", 1.0))).disk_peaks("edge.vx");
    let after = run(scene(path, with_param(p, "beta_p", last.beta))).disk_peaks("edge.vx");
    let rows = [];
    for i in 0..before.y.len() { rows.push([before.y[i], before.r[i], before.peak_abs[i], after.peak_abs[i]]); }
    save_csv(`fig6/boundary_${name}.csv`, ["y", "r", "peak_beta1", "peak_calibrated"], rows);
    print(`${name}: beta=1 M_out ${trace[0].m_out} -> calibrated beta ${last.beta} in ${trace.len()} runs; boundary peak spread ${spread(before.peak_abs)} (beta=1), ${spread(after.peak_abs)} (calibrated)`);
}
print("CSV files in out/fig6/");
