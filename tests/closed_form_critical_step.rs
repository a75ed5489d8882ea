//! The critical time step (`physics::critical_step`) against models whose
//! highest frequency is known in closed form: a fixed-fixed 1D chain
//! (`omega_max = 2 sqrt(k / m) sin(N pi / 2 (N + 1))`) and a periodic
//! square lattice with shear springs, rotations and bond moments (the
//! largest eigenvalue of its 3 x 3 Bloch matrix over the lattice's wave
//! vectors).

mod common;
use common::*;

use std::f64::consts::PI;

// ---------------------------------------------------------------------
// 4. Critical time step
// ---------------------------------------------------------------------

const RHO: f64 = 2500.0;
const RADIUS: f64 = 0.25;
const E_C: f64 = 1e9;
const E_B: f64 = 3e9;
const KAPPA: f64 = 1.5;
const KAPPA_B: f64 = 3.0;
const RADIUS_MULT: f64 = 1.2;

fn lattice_material() -> String {
    format!(
        "material rock {{ density = {RHO} kg/m3  E_c = {E_C} Pa  kappa = {KAPPA}  \
         bond {{ E_b = {E_B} Pa  kappa = {KAPPA_B}  radius_mult = {RADIUS_MULT} }} }}\n"
    )
}

/// The closed-form springs of one bonded pair of equal disks (docs/method.md
/// §2): normal `E_c + kbn Ab`, shear `E_c / kappa + kbn Ab / kappa_b`,
/// rotational `kbn Ib`, with `kbn = E_b / 2r`, `rb = eta r`, `Ab = 2 rb`,
/// `Ib = (2/3) rb^3`; the disk's mass `rho D^2` (bulk density over a
/// lattice cell) and inertia `m r^2 / 2`.
fn pair_springs() -> (f64, f64, f64, f64, f64) {
    let kbn = E_B / (2.0 * RADIUS);
    let rb = RADIUS_MULT * RADIUS;
    let (ab, ib) = (2.0 * rb, 2.0 / 3.0 * rb.powi(3));
    let kn = E_C + kbn * ab;
    let ks = E_C / KAPPA + kbn * ab / KAPPA_B;
    let kr = kbn * ib;
    let m = RHO * (2.0 * RADIUS).powi(2);
    (kn, ks, kr, m, m * RADIUS * RADIUS / 2.0)
}

fn compile(dir: &std::path::Path, name: &str, text: &str) -> demwave::plan::compile::Compiled {
    let path = write_scene(dir, name, text);
    let scene = demwave::load_scene(&path, &[]).unwrap_or_else(|e| panic!("{e}"));
    demwave::compile(&scene).unwrap_or_else(|d| panic!("{}", d.render(&scene.path, &scene.text)))
}

/// The estimate's `omega_max^2 = theta + r` and its relative residual;
/// `theta = omega^2 / (1 + residual)`.
fn estimate(c: &demwave::plan::compile::Compiled) -> (f64, f64) {
    let critical = c.step.critical.expect("a critical step");
    assert_eq!(c.step.limit, critical.dt, "the limit is the critical step");
    ((2.0 / critical.dt).powi(2), critical.residual)
}

/// The estimate against the exact `omega_max^2`: the Ritz value `theta`
/// is never above it, `theta + r` (what the step is taken from) never below
/// it, `r` is below 1e-3 of theta (docs/time_step.md: 1.9e-3 on the paper
/// bar, 80 steps), and where the 80 steps span the free degrees of freedom
/// (`exhaustive`) theta is the eigenvalue to 1e-12.
fn check_bracket(case: &str, theta: f64, lambda: f64, residual: f64, exact: f64, exhaustive: bool) {
    assert!(theta <= exact * (1.0 + 1e-12), "{case}: Ritz value {theta:e} above the eigenvalue {exact:e}");
    assert!(lambda >= exact * (1.0 - 1e-12), "{case}: theta + residual {lambda:e} below the eigenvalue {exact:e}");
    assert!(residual < 1e-3, "{case}: residual {residual:e}");
    if exhaustive {
        assert!((theta / exact - 1.0).abs() < 1e-12, "{case}: Ritz value {theta:e}, eigenvalue {exact:e}");
    }
}

/// Largest eigenvalue of a real symmetric 3 x 3 matrix, by cyclic Jacobi
/// rotations (to round-off).
fn largest_eigenvalue_3(mut a: [[f64; 3]; 3]) -> f64 {
    for _ in 0..50 {
        let off = a[0][1].powi(2) + a[0][2].powi(2) + a[1][2].powi(2);
        if off <= 1e-30 * (a[0][0].powi(2) + a[1][1].powi(2) + a[2][2].powi(2)) {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let (c, s) = (1.0 / (t * t + 1.0).sqrt(), t / (t * t + 1.0).sqrt());
            // a <- J^T a J with J the rotation in the (p, q) plane.
            for row in a.iter_mut() {
                let (akp, akq) = (row[p], row[q]);
                row[p] = c * akp - s * akq;
                row[q] = s * akp + c * akq;
            }
            let (rp, rq) = (a[p], a[q]);
            a[p] = std::array::from_fn(|k| c * rp[k] - s * rq[k]);
            a[q] = std::array::from_fn(|k| s * rp[k] + c * rq[k]);
        }
    }
    a[0][0].max(a[1][1]).max(a[2][2])
}

/// A 1D chain of N equal bonded disks between two fixed ones, only x free:
/// `M^-1 K = (k / m) tridiag(-1, 2, -1)`, `omega_max^2 = (4 k / m)
/// sin^2(N pi / 2 (N + 1))`, `k = E_c + kbn Ab` (the contact's and the
/// bond's normal springs in parallel; `radius_mult = 1.2` so `Ab = 2.4 r`),
/// `m = rho D^2` (the bulk density over a lattice cell). For N = 40 the
/// Lanczos iteration spans the free degrees of freedom (it stops on an
/// invariant subspace) and must find the eigenvalue to 1e-12; for N = 400
/// it does not (the top eigenvalues are 5e-5 apart), and the exact value
/// must lie in the bracket `[theta, theta + r]` the code reports, `r`
/// below 1e-3 (`check_bracket`). Leaving out the bond (k = E_c: a factor
/// 4.6), taking `Ab = 2 r` (1.2), or the disk's mass as `rho pi r^2`
/// instead of `rho D^2` (pi / 4) is far outside these.
#[test]
fn critical_step_of_a_fixed_fixed_chain_is_the_closed_form() {
    let dir = tmp_dir("gaps-chain");
    let (kn, _, _, m, _) = pair_springs();
    for n in [40usize, 400] {
        let text = format!(
            "{}pack chain {{ pattern = A  box = (0, 0, {}, {})  radius = {RADIUS} }}\n\
             fix all y rotation\nfix left x\nfix right x\nrun {{ duration = 1 ms }}\n",
            lattice_material(),
            (n + 2) as f64 * 2.0 * RADIUS,
            2.0 * RADIUS
        );
        let c = compile(&dir, &format!("chain{n}.dem"), &text);
        assert_eq!(c.world.disks.len(), n + 2);
        assert_eq!((c.world.contacts.len(), c.world.contacts.bonded), (n + 1, n + 1), "the chain's bonds and no other pair");
        let exact = 4.0 * kn / m * (n as f64 * PI / (2.0 * (n as f64 + 1.0))).sin().powi(2);
        let (lambda, residual) = estimate(&c);
        let theta = lambda / (1.0 + residual);
        let dt_exact = 2.0 / exact.sqrt();
        eprintln!(
            "chain N = {n}: critical step {:.10e} s, closed form {dt_exact:.10e} s (rel {:.2e}); theta / exact - 1 = {:.2e}, residual {residual:.2e}; \
             disk mass {} (closed form {m})",
            c.dt_limit,
            c.dt_limit / dt_exact - 1.0,
            theta / exact - 1.0,
            c.world.disks.mass[1]
        );
        check_bracket(&format!("chain N = {n}"), theta, lambda, residual, exact, n == 40);
    }
}

/// A periodic N x N square lattice of equal bonded disks, every degree of
/// freedom free: a Bloch wave `(Ux, Uy, i Theta) e^{i q.x}` (phases `px =
/// qx D`, `py = qy D` of the N x N allowed wave vectors `2 pi j / N`) sees
/// the real symmetric matrix (per cell: one bond along x, one along y)
/// `Dxx = 4 kn sx^2 + 4 ks sy^2`, `Dyy = 4 kn sy^2 + 4 ks sx^2`,
/// `DxT = 2 r ks sin py`, `DyT = -2 r ks sin px`, `DTT = 4 ks r^2 (cx^2 +
/// cy^2) + 4 kr (sx^2 + sy^2)` (`s = sin(p / 2)`, `c = cos(p / 2)`),
/// scaled by `M^-1/2` (`m, m, I`); `omega_max^2` is its largest
/// eigenvalue over the wave vectors. With these springs (`kappa = 1.5`,
/// bond `kappa = 3`, `radius_mult = 1.2`) it lies at `px = py = 3 pi / 2`,
/// a mode coupling translation and spin, 5 % or more above each uncoupled
/// candidate (the spin at q = 0, `16 ks / m`; the corner translation, `4
/// (kn + ks) / m`; the corner's bond rotation, `8 kr / I`), so the normal
/// and shear springs, their lever arms, the bond's moment, the mass and
/// the inertia all set it. N = 4 (48 degrees of freedom, spanned) must
/// match to 1e-12; N = 12 (432) must lie in the reported bracket, as for
/// the chain.
#[test]
fn critical_step_of_a_periodic_lattice_is_its_dispersion_maximum() {
    let dir = tmp_dir("gaps-lattice");
    let (kn, ks, kr, m, inertia) = pair_springs();
    let r = RADIUS;
    for n in [4usize, 12] {
        let side = n as f64 * 2.0 * r;
        let text = format!(
            "{}pack grid {{ pattern = A  box = (0, 0, {side}, {side})  radius = {r}  periodic = x, y }}\nrun {{ duration = 1 ms }}\n",
            lattice_material()
        );
        let c = compile(&dir, &format!("grid{n}.dem"), &text);
        assert_eq!(c.world.disks.len(), n * n);
        assert_eq!((c.world.contacts.len(), c.world.contacts.bonded), (2 * n * n, 2 * n * n), "nearest-neighbour bonds only");
        let mut exact = 0.0f64;
        let mut at = (0, 0);
        for jx in 0..n {
            for jy in 0..n {
                let (px, py) = (2.0 * PI * jx as f64 / n as f64, 2.0 * PI * jy as f64 / n as f64);
                let (sx, sy) = ((px / 2.0).sin().powi(2), (py / 2.0).sin().powi(2));
                let (cx, cy) = ((px / 2.0).cos().powi(2), (py / 2.0).cos().powi(2));
                let dxx = 4.0 * kn * sx + 4.0 * ks * sy;
                let dyy = 4.0 * kn * sy + 4.0 * ks * sx;
                let dxt = 2.0 * r * ks * py.sin();
                let dyt = -2.0 * r * ks * px.sin();
                let dtt = 4.0 * ks * r * r * (cx + cy) + 4.0 * kr * (sx + sy);
                let mi = (m * inertia).sqrt();
                let lam = largest_eigenvalue_3([[dxx / m, 0.0, dxt / mi], [0.0, dyy / m, dyt / mi], [dxt / mi, dyt / mi, dtt / inertia]]);
                if lam > exact {
                    (exact, at) = (lam, (jx, jy));
                }
            }
        }
        let (lambda, residual) = estimate(&c);
        let theta = lambda / (1.0 + residual);
        eprintln!(
            "periodic lattice {n} x {n}: omega_max^2 estimate {lambda:.10e}, dispersion maximum {exact:.10e} at j = {at:?} (rel {:.2e}); \
             theta / exact - 1 = {:.2e}, residual {residual:.2e}; spin mode 16 ks / m = {:.6e}, corner translation 4 (kn + ks) / m = {:.6e}",
            lambda / exact - 1.0,
            theta / exact - 1.0,
            16.0 * ks / m,
            4.0 * (kn + ks) / m
        );
        // The maximum is a coupled mode, above both uncoupled candidates.
        assert!(exact > 1.05 * (16.0 * ks / m).max(4.0 * (kn + ks) / m).max(8.0 * kr / inertia), "{n} x {n}: uncoupled maximum");
        check_bracket(&format!("periodic lattice {n} x {n}"), theta, lambda, residual, exact, n == 4);
    }
}
