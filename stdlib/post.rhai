// Post-processing helpers for histories (arrays of numbers).
//
//   import "post" as post;
//   let r = run(scene("bar.dem"));
//   let refl = post::reflection_ratio(r.t, r.history("P4.vx"), 0.32, 0.45, 0.5);

/// Largest absolute value of an array (0 for an empty one).
fn max_abs(v) {
    let m = 0.0;
    for x in v {
        if abs(x) > m { m = abs(x); }
    }
    m
}

/// The values of `v` whose times `t` lie in [t0, t1].
fn window(t, v, t0, t1) {
    let out = [];
    for i in 0..t.len() {
        if t[i] >= t0 && t[i] <= t1 { out.push(v[i]); }
    }
    out
}

/// Peak of |v| in [t0, t1] over the incident peak: the reflection ratio
/// when the window holds only the reflected wave.
fn reflection_ratio(t, v, t0, t1, incident_peak) {
    max_abs(window(t, v, t0, t1)) / incident_peak
}

/// Time of the peak of |v|.
fn peak_time(t, v) {
    let m = -1.0;
    let at = 0.0;
    for i in 0..t.len() {
        if abs(v[i]) > m { m = abs(v[i]); at = t[i]; }
    }
    at
}
