//! A bond block's strengths as rock engineers write them: a tensile
//! strength, and a shear strength or a cohesion with a friction angle
//! (Mohr-Coulomb), each a value or a mean with its scatter.

use crate::diag::Diag;
use crate::lang::fields::{number, Fields};
use crate::lang::units::Dim;
use crate::lang::value::ValueKind;
use crate::scene::BondSpec;

/// The largest friction angle taken, in degrees: `tan phi` grows without
/// bound toward 90.
const MOST_DEGREES: f64 = 85.0;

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
        (None, None, None) => (f64::INFINITY, 0.0),
    };
    let (tensile, tensile_sd) = tensile.map_or((f64::INFINITY, 0.0), |(m, sd, _)| (m, sd));
    Ok(BondSpec { e_b: 0.0, kappa: 1.0, radius_mult: 1.0, tensile_strength: tensile, shear_strength: shear, tensile_sd, shear_sd, tan_phi })
}

/// A strength field: a positive pressure, or `(mean, sd)` (a positive
/// mean and a standard deviation of zero or more); with where it is.
fn strength(g: &mut Fields, key: &str) -> Result<Option<(f64, f64, crate::diag::Span)>, Diag> {
    let Some(v) = g.value(key)? else { return Ok(None) };
    let what = format!("`{key}`");
    let (mean, sd) = match &v.kind {
        ValueKind::Tuple(items) if items.len() == 2 => (number(&items[0], Dim::PRESSURE, &what)?, number(&items[1], Dim::PRESSURE, &what)?),
        ValueKind::Tuple(_) => {
            return Err(Diag::at(v.span, format!("{what} is a strength or (mean, sd), e.g. (2 MPa, 0.4 MPa)")));
        }
        _ => (number(&v, Dim::PRESSURE, &what)?, 0.0),
    };
    if mean.is_nan() || mean <= 0.0 || !mean.is_finite() {
        return Err(Diag::at(v.span, format!("{what} must be a positive, finite pressure; got {}", crate::diag::num(mean))));
    }
    if sd.is_nan() || sd < 0.0 || !sd.is_finite() {
        return Err(Diag::at(v.span, format!("{what}'s standard deviation must be zero or positive; got {}", crate::diag::num(sd))));
    }
    Ok(Some((mean, sd, v.span)))
}
