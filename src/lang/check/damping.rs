//! A material's `damping { ... }` block: Rayleigh damping by a ratio at two
//! frequencies or by its two coefficients, or a frequency-independent
//! ratio over a band.

use crate::diag::{num, Diag};
use crate::lang::ast::Block;
use crate::lang::fields::{keyword, number, tuple, Fields};
use crate::lang::units::Dim;
use crate::lang::value::Env;
use crate::scene::{ConstantQ, Damping, Rayleigh, MECHANISMS};

const BLOCK_FIELDS_DAMPING: &[&str] = &["rayleigh", "alpha", "beta", "ratio", "band", "form"];

/// The damping a material declares; none for a ratio of zero (so that a
/// param can turn it off) or both coefficients zero.
pub(super) fn material_damping(b: &Block, env: &Env, material: &str) -> Result<Option<Damping>, Diag> {
    let mut f = Fields::new(b, env, format!("the damping block of material `{material}`"))?;
    let coefficients = f.has("alpha") || f.has("beta");
    let constant = f.has("ratio") || f.has("band");
    if constant && (coefficients || f.has("rayleigh")) {
        let other = if coefficients { "the coefficients `alpha` and `beta`" } else { "`rayleigh`" };
        let span = f.value(if f.has("ratio") { "ratio" } else { "band" })?.map_or(b.span, |v| v.span);
        return Err(Diag::at(span, format!("give either a frequency-independent `ratio` with its `band` or {other}, not both")));
    }
    if constant {
        let form = match f.value("form")? {
            Some(v) => keyword(&v, &["constant", "rayleigh"], "damping form")?,
            None => "constant".to_string(),
        };
        let damping = ratio_over_band(&mut f, &form)?;
        f.finish(BLOCK_FIELDS_DAMPING)?;
        return Ok(damping);
    }
    if let Some(v) = f.value("form")? {
        return Err(Diag::at(v.span, "`form` goes with `ratio` and `band`").with_help("`ratio = 0.05  band = (f1, f2)  form = rayleigh`"));
    }
    let damping = match f.value("rayleigh")? {
        Some(v) if coefficients => {
            return Err(Diag::at(v.span, "give either `rayleigh = (ratio, f1, f2)` or the coefficients `alpha` and `beta`, not both"))
        }
        Some(v) => {
            let parts = tuple(&v, 3, "rayleigh (ratio, f1, f2)")?;
            let ratio = number(&parts[0], Dim::NONE, "the damping ratio")?;
            if !(0.0..1.0).contains(&ratio) {
                return Err(Diag::at(parts[0].span, format!("the damping ratio must be at least 0 and below 1, got {}", num(ratio))));
            }
            if ratio == 0.0 {
                // Elastic: the frequencies (which a scene may derive from
                // what makes them meaningless then) are not read.
                f.finish(BLOCK_FIELDS_DAMPING)?;
                return Ok(None);
            }
            let (f1, f2) = (number(&parts[1], Dim::FREQUENCY, "f1")?, number(&parts[2], Dim::FREQUENCY, "f2")?);
            if f1 <= 0.0 || f2 <= f1 {
                return Err(Diag::at(
                    v.span,
                    format!("the frequencies must be positive with f2 above f1, got {} Hz and {} Hz", num(f1), num(f2)),
                )
                .with_help("e.g. the site's first resonance and five times it"));
            }
            Rayleigh::from_ratio(ratio, f1, f2)
        }
        None if coefficients => Rayleigh {
            alpha: f.positive("alpha", Dim::FREQUENCY, Some(0.0), true)?,
            beta: f.positive("beta", Dim::TIME, Some(0.0), true)?,
            ratio_at: None,
        },
        None => {
            return Err(f.missing("rayleigh").with_help(
                "`rayleigh = (ratio, f1, f2)`, `alpha = ... /s` and `beta = ... s`, or `ratio = ...` with `band = (f_lo, f_hi)`",
            ))
        }
    };
    f.finish(BLOCK_FIELDS_DAMPING)?;
    Ok((damping.alpha > 0.0 || damping.beta > 0.0).then_some(Damping::Rayleigh(damping)))
}

/// The widest band, as high over low frequency, that the mechanisms hold
/// the ratio over within [`FIT_TOLERANCE`].
const WIDEST_BAND: f64 = 1e3;
const FIT_TOLERANCE: f64 = 0.05;

/// `ratio = xi  band = (f_lo, f_hi)`: frequency-independent damping over
/// the band (`form = constant`, the default), or Rayleigh damping with the
/// ratio at the band's ends (`form = rayleigh`).
fn ratio_over_band(f: &mut Fields, form: &str) -> Result<Option<Damping>, Diag> {
    let (ratio, span) = f.req_num("ratio", Dim::NONE)?;
    if !(0.0..0.5).contains(&ratio) {
        return Err(Diag::at(span, format!("the damping ratio must be at least 0 and below 0.5, got {}", num(ratio))));
    }
    let band = f.required("band")?;
    if ratio == 0.0 {
        // Elastic: the band (which a scene may derive from what makes it
        // meaningless then) is not read.
        return Ok(None);
    }
    let parts = tuple(&band, 2, "band (f_lo, f_hi)")?;
    let (lo, hi) = (number(&parts[0], Dim::FREQUENCY, "f_lo")?, number(&parts[1], Dim::FREQUENCY, "f_hi")?);
    if lo <= 0.0 || hi <= lo {
        return Err(Diag::at(band.span, format!("the band must be positive with f_hi above f_lo, got {} Hz to {} Hz", num(lo), num(hi))));
    }
    if form == "rayleigh" {
        return Ok(Some(Damping::Rayleigh(Rayleigh::from_ratio(ratio, lo, hi))));
    }
    if hi / lo > WIDEST_BAND {
        return Err(Diag::at(
            band.span,
            format!("the band spans {:.0} times its lowest frequency; at most {WIDEST_BAND:.0} (three decades)", hi / lo),
        )
        .with_help("a site's band of interest, e.g. (0.3 Hz, 30 Hz)"));
    }
    let q = ConstantQ::fit(ratio, (lo, hi)).ok_or_else(|| Diag::at(band.span, "no relaxation mechanisms fit this ratio over this band"))?;
    let worst = q.worst_deviation();
    if worst > FIT_TOLERANCE {
        return Err(Diag::at(
            span,
            format!("{MECHANISMS} relaxation mechanisms hold this ratio over the band only within {:.1} %", 100.0 * worst),
        )
        .with_help("a smaller ratio or a narrower band"));
    }
    Ok(Some(Damping::Constant(q)))
}
