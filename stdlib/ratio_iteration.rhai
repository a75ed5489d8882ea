// Calibration of a viscous boundary's factor beta (docs/method.md §4).
//
//   import "ratio_iteration" as cal;
//   let trace = cal::ratio_iteration("bar_lf_rv.dem", #{pattern: "B"}, "beta_p",
//                                    "P5.vx", 0.5, 1.0, 0.001, 30, false);
//
// Arguments of both methods:
//   path        the scene file
//   params      overrides kept fixed in every run, e.g. #{pattern: "B"}
//   beta_param  the param that sets the boundary's beta (e.g. "beta_p")
//   monitor     the boundary disk's velocity history, e.g. "P5.vx"
//   m_in        the input peak M_in
//   beta0       the starting beta
//   eps         stop when |r - 1| < eps
//   max_iter    at most this many runs
//   input       false for an absorbing boundary (r = M_out / M_in),
//               true for an input boundary (r = M_in / M_out)
// Both return the trace: one map per run,
//   #{iteration, beta, m_out, m_in, ratio, seconds}
// and the last entry's beta is the calibrated one when |ratio - 1| < eps.

/// One run at `beta`: its boundary peak and ratio.
fn peak_ratio(path, params, beta_param, monitor, m_in, beta, input) {
    let p = params;
    p[beta_param] = beta;
    let r = run(scene(path, p));
    let m_out = r.peak(monitor);
    let ratio = if input { m_in / m_out } else { m_out / m_in };
    #{ beta: beta, m_out: m_out, m_in: m_in, ratio: ratio, seconds: r.wall_seconds }
}

/// The paper's method exactly: beta <- beta * r until |r - 1| < eps.
fn ratio_iteration(path, params, beta_param, monitor, m_in, beta0, eps, max_iter, input) {
    let trace = [];
    let beta = beta0;
    for it in 1..=max_iter {
        let row = peak_ratio(path, params, beta_param, monitor, m_in, beta, input);
        row.iteration = it;
        trace.push(row);
        if abs(row.ratio - 1.0) < eps {
            break;
        }
        beta *= row.ratio;
    }
    trace
}

/// Accelerated: a one-shot estimate from the 1D impedance model, then the
/// secant method on r(beta) = 1.
///   absorbing: r = 2 / (1 + x)    input: r = (1 + x) / (2 x),   x = beta / beta_opt
fn secant_iteration(path, params, beta_param, monitor, m_in, beta0, eps, max_iter, input) {
    let trace = [];
    let b_prev = beta0;
    let row = peak_ratio(path, params, beta_param, monitor, m_in, b_prev, input);
    row.iteration = 1;
    trace.push(row);
    let g_prev = row.ratio - 1.0;
    if abs(g_prev) < eps {
        return trace;
    }
    let r = row.ratio;
    let b = if input {
        if 2.0 * r - 1.0 > 0.0 { b_prev * (2.0 * r - 1.0) } else { b_prev * r }
    } else {
        if r < 2.0 { b_prev * r / (2.0 - r) } else { b_prev * r }
    };
    for it in 2..=max_iter {
        let row = peak_ratio(path, params, beta_param, monitor, m_in, b, input);
        row.iteration = it;
        trace.push(row);
        let g = row.ratio - 1.0;
        if abs(g) < eps {
            break;
        }
        let next = if g != g_prev { b - g * (b - b_prev) / (g - g_prev) } else { b * row.ratio };
        // Keep beta positive and the step sane.
        if next <= 0.0 || next > 4.0 * b || next < 0.25 * b {
            next = b * row.ratio;
        }
        b_prev = b;
        g_prev = g;
        b = next;
    }
    trace
}
