//! A bond block's strengths as rock engineers write them: a tensile
//! strength, and a shear strength or a cohesion with a friction angle
//! (Mohr-Coulomb), each a value, a mean with its standard deviation, or a
//! Weibull scale and modulus.

use crate::diag::Diag;
use crate::lang::fields::{number, Fields};
use crate::lang::units::Dim;
use crate::lang::value::ValueKind;
use crate::scene::{BondSpec, Scatter};

/// The largest friction angle taken, in degrees: `tan phi` grows without
/// bound toward 90.
const MOST_DEGREES: f64 = 85.0;

/// The Weibull moduli taken: below 1 the scatter is wider than an
/// exponential's; past 100 it is a single strength.
const MIN_MODULUS: f64 = 1.0;
const MAX_MODULUS: f64 = 100.0;

/// The strength fields of a bond block, in a spec whose other fields the
/// caller sets.
pub(super) fn bond_strengths(g: &mut Fields) -> Result<BondSpec, Diag> {
    let tensile = strength(g, "tensile_strength")?;
    let shear = strength(g, "shear_strength")?;
    let cohesion = strength(g, "cohesion")?;
    let angle = g.value("friction_angle")?;
    let tan_phi = match &angle {
        None => 0.0,
        Some(v) => {
            let deg = number(v, Dim::NONE, "`friction_angle` (degrees)")?;
            if !(0.0..=MOST_DEGREES).contains(&deg) {
                return Err(Diag::at(
                    v.span,
                    format!("`friction_angle` is in degrees, from 0 to {MOST_DEGREES}; got {}", crate::diag::num(deg)),
                ));
            }
            deg.to_radians().tan()
        }
    };
    let (shear, shear_sd) = match (shear, cohesion, &angle) {
        (Some((_, _, s)), Some((_, _, c)), _) => {
            return Err(Diag::at(c, "give a bond `cohesion` (with a `friction_angle`) or a `shear_strength`, not both")
                .with_cause(s, "the shear strength is given here"))
        }
        (Some(_), None, Some(a)) => {
            return Err(Diag::at(a.span, "a `friction_angle` goes with a `cohesion`, not a `shear_strength`: write `cohesion = ...`"))
        }
        (None, None, Some(a)) => return Err(Diag::at(a.span, "a `friction_angle` needs a `cohesion` beside it")),
        (Some((m, sd, _)), None, None) | (None, Some((m, sd, _)), _) => (m, sd),
        (None, None, None) => (f64::INFINITY, Scatter::None),
    };
    let (tensile, tensile_scatter) = tensile.map_or((f64::INFINITY, Scatter::None), |(m, sd, _)| (m, sd));
    Ok(BondSpec {
        e_b: 0.0,
        kappa: 1.0,
        radius_mult: 1.0,
        tensile_strength: tensile,
        shear_strength: shear,
        tensile_scatter,
        shear_scatter: shear_sd,
        tan_phi,
    })
}

/// A strength field: `none`; a positive pressure; `(mean, sd)` (a positive mean
/// and a standard deviation of zero or more); or `weibull(scale, m)` (a
/// positive scale and a modulus of at least 1); with where it is.
fn strength(g: &mut Fields, key: &str) -> Result<Option<(f64, Scatter, crate::diag::Span)>, Diag> {
    let Some(v) = g.value(key)? else { return Ok(None) };
    // `none`: unbreakable, as if not written (a param that switches a
    // strength on, `param sigma_t = none`, set with `--set sigma_t=2MPa`).
    if matches!(&v.kind, ValueKind::Word(w) | ValueKind::Str(w) if w == "none") {
        return Ok(None);
    }
    let what = format!("`{key}`");
    let (value, scatter) = match &v.kind {
        ValueKind::Tuple(items) if items.len() == 2 => {
            let (mean, sd) = (number(&items[0], Dim::PRESSURE, &what)?, number(&items[1], Dim::PRESSURE, &what)?);
            if sd.is_nan() || sd < 0.0 || !sd.is_finite() {
                return Err(Diag::at(
                    v.span,
                    format!("{what}'s standard deviation must be zero or positive; got {}", crate::diag::num(sd)),
                ));
            }
            (mean, if sd > 0.0 { Scatter::Normal(sd) } else { Scatter::None })
        }
        ValueKind::Call(name, args) if name == "weibull" && args.len() == 2 => {
            let (scale, m) = (number(&args[0], Dim::PRESSURE, &what)?, number(&args[1], Dim::NONE, "a Weibull modulus")?);
            if m.is_nan() || !(MIN_MODULUS..=MAX_MODULUS).contains(&m) {
                return Err(Diag::at(
                    args[1].span,
                    format!("a Weibull modulus is from {MIN_MODULUS} to {MAX_MODULUS} (rock: about 3 to 20); got {}", crate::diag::num(m)),
                ));
            }
            (scale, Scatter::Weibull(m))
        }
        ValueKind::Tuple(_) | ValueKind::Call(..) => {
            return Err(Diag::at(v.span, format!("{what} is a strength, (mean, sd) or weibull(scale, m), e.g. (2 MPa, 0.4 MPa)")));
        }
        _ => (number(&v, Dim::PRESSURE, &what)?, Scatter::None),
    };
    if value.is_nan() || value <= 0.0 || !value.is_finite() {
        return Err(Diag::at(v.span, format!("{what} must be a positive, finite pressure; got {}", crate::diag::num(value))));
    }
    Ok(Some((value, scatter, v.span)))
}
