//! Waves: the analytic pulses, tables, and ground motions as data
//! (`record("file.AT2")`, or a `wave` block whose `data` is a record or a
//! table of a declared quantity and unit, with a filter and a baseline
//! correction).

use std::path::Path;

use super::Checker;
use crate::diag::{line_col, Diag, Span};
use crate::io::files::{self, ReadAccess};
use crate::lang::ast::Block;
use crate::lang::fields::{keyword, number, Fields};
use crate::lang::limits::MAX_TABLE_BYTES;
use crate::lang::units::Dim;
use crate::lang::value::{Value, ValueKind};
use crate::scene::*;
use crate::signal::baseline::Baseline;
use crate::waves::record::{self, DataQuantity, Processing};

const BLOCK_FIELDS_WAVE: &[&str] = &["data", "quantity", "unit", "scale", "baseline", "filter", "filter_order", "delay"];
const BASELINES: &[&str] = &["none", "linear", "quadratic"];
const WAVEFORMS: &str =
    "raised_cosine(M, T), lamb(P0, T), ricker(peak, f0), table(\"file.csv\"[, scale]), record(\"file.AT2\"[, scale]), constant(v)";

/// Data read from a file, before processing: samples every `h` from t = 0,
/// or a table's own times.
enum Data {
    Uniform { h: f64, samples: Vec<f64>, quantity: DataQuantity, unit: &'static str },
    Table { t: Vec<f64>, v: Vec<f64> },
}

impl Checker {
    /// A waveform value: an analytic pulse, a table (velocity, m/s), or a
    /// record (processed with its defaults: see [`Checker::wave_block`]).
    pub(super) fn wave(&self, v: &Value) -> Result<WaveShape, Diag> {
        match self.waveform(v)? {
            Ok(shape) => Ok(shape),
            Err((Data::Table { t, v }, scale)) => Ok(WaveShape::Table { t, v: v.into_iter().map(|x| x * scale).collect() }),
            Err((Data::Uniform { h, samples, quantity, unit }, scale)) => {
                let p = default_processing(quantity, unit, scale);
                record::process(&samples, h, &p).map(WaveShape::Motion).map_err(|m| Diag::at(v.span, m))
            }
        }
    }

    /// `wave NAME { data = ...  quantity = ...  unit = ...  baseline = ...
    /// filter = (f1, f2)  filter_order = n  scale = s  delay = t }`.
    pub(super) fn wave_block(&self, b: &Block) -> Result<Wave, Diag> {
        let name = self.block_name(b, "wave")?;
        let mut f = Fields::new(b, &self.env, format!("wave `{name}`"))?;
        let data = f.required("data")?;
        let delay = f.num_or("delay", Dim::TIME, 0.0)?;
        let scale_value = f.value("scale")?;
        let scale = scale_value.as_ref().map(|v| number(v, Dim::NONE, "scale")).transpose()?.unwrap_or(1.0);
        let quantity_value = f.value("quantity")?;
        let unit_value = f.value("unit")?;
        let baseline_value = f.value("baseline")?;
        let filter_value = f.value("filter")?;
        let order_value = f.value("filter_order")?;
        f.finish(BLOCK_FIELDS_WAVE)?;
        let processing_fields = [&quantity_value, &unit_value, &baseline_value, &filter_value, &order_value];
        let shape = match self.waveform(&data)? {
            Ok(shape) => {
                if let Some(v) = processing_fields.iter().find_map(|v| v.as_ref()) {
                    return Err(Diag::at(
                        v.span,
                        "quantity, unit, baseline and filter apply to data read from a file (a table or a record)",
                    ));
                }
                shape.scaled(scale)
            }
            Err((raw, table_scale)) => {
                let (file_quantity, file_unit) = match &raw {
                    Data::Uniform { quantity, unit, .. } => (Some(*quantity), Some(*unit)),
                    Data::Table { .. } => (None, None),
                };
                let quantity = match &quantity_value {
                    Some(v) => {
                        let q = DataQuantity::parse(&keyword(v, DataQuantity::NAMES, "quantity")?).unwrap();
                        if let Some(fq) = file_quantity.filter(|fq| *fq != q) {
                            return Err(Diag::at(
                                v.span,
                                format!("this record holds {} (its file type says so), not {}", fq.name(), q.name()),
                            ));
                        }
                        q
                    }
                    None => file_quantity.unwrap_or(DataQuantity::Velocity),
                };
                let unit = match &unit_value {
                    Some(v) => self.unit(v, quantity, quantity_value.as_ref())?,
                    None => {
                        let u = file_unit.unwrap_or(quantity.units().iter().find(|(_, f)| *f == 1.0).unwrap().0);
                        (u.to_string(), quantity.factor(u).unwrap())
                    }
                };
                let baseline = match &baseline_value {
                    Some(v) => match keyword(v, BASELINES, "baseline")?.as_str() {
                        "none" => Baseline::None,
                        "linear" => Baseline::Linear,
                        _ => Baseline::Quadratic,
                    },
                    None if quantity == DataQuantity::Velocity && file_quantity.is_none() => Baseline::None,
                    None => Baseline::Linear,
                };
                let filter = filter_value.as_ref().map(filter_corners).transpose()?;
                let filter_order = match &order_value {
                    Some(v) => {
                        let n = number(v, Dim::NONE, "filter_order")?;
                        if !(1.0..=8.0).contains(&n) || n.fract() != 0.0 {
                            return Err(Diag::at(v.span, "filter_order must be a whole number from 1 to 8"));
                        }
                        n as u32
                    }
                    None => 4,
                };
                let scale = scale * table_scale;
                let p = Processing { quantity, unit, scale, baseline, filter, filter_order };
                match raw {
                    // A velocity table left as it is: its own samples, interpolated.
                    Data::Table { t, v } if quantity == DataQuantity::Velocity && baseline == Baseline::None && filter.is_none() => {
                        let factor = p.unit.1 * p.scale;
                        WaveShape::Table { t, v: v.into_iter().map(|x| x * factor).collect() }
                    }
                    Data::Table { t, v } => {
                        if t[0] != 0.0 {
                            return Err(Diag::at(
                                data.span,
                                format!("a table of {} starts at t = 0 (this one at {} s); use `delay` to shift it", quantity.name(), t[0]),
                            ));
                        }
                        let (h, samples) = record::uniform(&t, &v).map_err(|m| Diag::at(data.span, m))?;
                        WaveShape::Motion(record::process(&samples, h, &p).map_err(|m| Diag::at(data.span, m))?)
                    }
                    Data::Uniform { h, samples, .. } => {
                        WaveShape::Motion(record::process(&samples, h, &p).map_err(|m| Diag::at(data.span, m))?)
                    }
                }
            }
        };
        Ok(Wave { name, shape, delay, span: b.name.as_ref().map(|n| n.span).unwrap_or(b.span) })
    }

    /// The unit of a data column: a word (`g`, `gal`) or text (`"cm/s2"`),
    /// checked against the declared quantity; a mismatch names both.
    fn unit(&self, v: &Value, quantity: DataQuantity, declared: Option<&Value>) -> Result<(String, f64), Diag> {
        let text = match (&v.word, &v.kind) {
            (Some(w), _) => w.clone(),
            (_, ValueKind::Str(s)) | (_, ValueKind::Word(s)) => s.clone(),
            _ => return Err(Diag::at(v.span, "expected a unit, e.g. `unit = g` or `unit = \"cm/s2\"`")),
        };
        quantity.factor(&text).map(|f| (text.clone(), f)).map_err(|m| {
            let cause = match declared {
                Some(d) => {
                    let (line, col) = line_col(&self.text, d.span.start);
                    format!("the quantity is declared `{}` at {line}:{col}", quantity.name())
                }
                None => format!("the quantity is {} by default", quantity.name()),
            };
            let hint =
                DataQuantity::of_unit(&text).map(|q| format!("; `{text}` is a unit of {}: write `quantity = {}`", q.name(), q.name()));
            Diag::at(v.span, format!("{m} ({cause}{})", hint.unwrap_or_default()))
        })
    }

    /// An analytic waveform (`Ok`), or data read from a file with the
    /// call's scale (`Err`, for the caller to process).
    fn waveform(&self, v: &Value) -> Result<Result<WaveShape, (Data, f64)>, Diag> {
        let ValueKind::Call(n, args) = &v.kind else {
            return Err(Diag::at(v.span, format!("expected a waveform: {WAVEFORMS}")));
        };
        let period = |a: &Value| -> Result<f64, Diag> {
            let t = number(a, Dim::TIME, "the period T")?;
            if t <= 0.0 {
                return Err(Diag::at(a.span, "the period T must be positive"));
            }
            Ok(t)
        };
        let amp = |a: &Value| -> Result<f64, Diag> {
            match &a.kind {
                ValueKind::Num(q) if q.v.is_finite() => Ok(q.v),
                _ => Err(Diag::at(a.span, "expected a finite number for the amplitude")),
            }
        };
        let file = |a: &Value, call: &str, example: &str| -> Result<(String, Span), Diag> {
            match &a.kind {
                ValueKind::Str(s) => Ok((s.clone(), a.span)),
                _ => Err(Diag::at(a.span, format!("{call} takes a file name in quotes, e.g. {call}(\"{example}\")"))),
            }
        };
        Ok(Ok(match (n.as_str(), args.len()) {
            ("raised_cosine", 2) => WaveShape::RaisedCosine { peak: amp(&args[0])?, period: period(&args[1])? },
            ("lamb", 2) => WaveShape::Lamb { amplitude: amp(&args[0])?, period: period(&args[1])? },
            ("constant", 1) => WaveShape::Constant(amp(&args[0])?),
            ("ricker", 2) => {
                let f0 = number(&args[1], Dim::FREQUENCY, "the peak frequency")?;
                if f0 <= 0.0 {
                    return Err(Diag::at(args[1].span, "the peak frequency must be positive"));
                }
                WaveShape::Ricker { peak: amp(&args[0])?, frequency: f0 }
            }
            ("table", 1) | ("table", 2) => {
                let (name, span) = file(&args[0], "table", "input.csv")?;
                let scale = if args.len() == 2 { amp(&args[1])? } else { 1.0 };
                let (t, v) = read_table(&self.access, &self.dir.join(&name)).map_err(|m| Diag::at(span, format!("table `{name}`: {m}")))?;
                return Ok(Err((Data::Table { t, v }, scale)));
            }
            ("record", 1) | ("record", 2) => {
                let (name, span) = file(&args[0], "record", "RSN1_HELENA.A_A-HMC180.AT2")?;
                let scale = if args.len() == 2 { amp(&args[1])? } else { 1.0 };
                let (quantity, unit) = peer_kind(&name).ok_or_else(|| {
                    Diag::at(span, format!("record `{name}`: the PEER NGA formats are .AT2 (acceleration, g), .VT2 (velocity, cm/s) and .DT2 (displacement, cm)"))
                        .with_help("a record in another format: convert it to a two-column table and use a `wave` block with `data = table(...)`, `quantity` and `unit`")
                })?;
                let text = read_text(&self.access, &self.dir.join(&name)).map_err(|m| Diag::at(span, format!("record `{name}`: {m}")))?;
                let (h, samples) = record::parse_at2(&text).map_err(|m| Diag::at(span, format!("record `{name}`: {m}")))?;
                return Ok(Err((Data::Uniform { h, samples, quantity, unit }, scale)));
            }
            _ => {
                return Err(Diag::at(v.span, format!("unknown waveform `{n}` with {} argument(s)", args.len()))
                    .suggest(n, ["raised_cosine", "lamb", "table", "record", "constant", "ricker"])
                    .or_help(format!("waveforms: {WAVEFORMS}")))
            }
        }))
    }
}

/// A record's defaults: its file's quantity and unit, a linear baseline, no filter.
fn default_processing(quantity: DataQuantity, unit: &str, scale: f64) -> Processing {
    Processing {
        quantity,
        unit: (unit.to_string(), quantity.factor(unit).expect("a PEER unit")),
        scale,
        baseline: Baseline::Linear,
        filter: None,
        filter_order: 4,
    }
}

/// What a PEER NGA file holds, by its extension.
fn peer_kind(name: &str) -> Option<(DataQuantity, &'static str)> {
    let ext = Path::new(name).extension()?.to_string_lossy().to_ascii_uppercase();
    match ext.as_str() {
        "AT2" => Some((DataQuantity::Acceleration, "g")),
        "VT2" => Some((DataQuantity::Velocity, "cm/s")),
        "DT2" => Some((DataQuantity::Displacement, "cm")),
        _ => None,
    }
}

/// `filter = (f1, f2)`: band-pass corners in Hz; 0 leaves that side open.
fn filter_corners(v: &Value) -> Result<(Option<f64>, Option<f64>), Diag> {
    let items = match &v.kind {
        ValueKind::Tuple(items) if items.len() == 2 => items,
        _ => return Err(Diag::at(v.span, "filter takes the band's corners, e.g. `filter = (0.1 Hz, 25 Hz)` (0 leaves a side open)")),
    };
    let low = number(&items[0], Dim::FREQUENCY, "the filter's low corner")?;
    let high = number(&items[1], Dim::FREQUENCY, "the filter's high corner")?;
    if low < 0.0 || high < 0.0 {
        return Err(Diag::at(v.span, "the filter's corners must not be negative"));
    }
    if low > 0.0 && high > 0.0 && high <= low {
        return Err(Diag::at(v.span, format!("the filter's high corner ({high} Hz) must be above its low corner ({low} Hz)")));
    }
    if low == 0.0 && high == 0.0 {
        return Err(Diag::at(v.span, "a filter with both corners open does nothing: leave `filter` out"));
    }
    Ok(((low > 0.0).then_some(low), (high > 0.0).then_some(high)))
}

fn read_text(access: &ReadAccess, path: &Path) -> Result<String, String> {
    let bytes = access.read(path, MAX_TABLE_BYTES).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    files::utf8(bytes).map_err(|e| {
        let (line, col) = line_col(&e.lossy, e.offset);
        format!("line {line}, column {col}: byte 0x{:02X} is not UTF-8 text", e.byte)
    })
}

/// A two-column CSV (t, value), optional header line, t increasing.
fn read_table(access: &ReadAccess, path: &Path) -> Result<(Vec<f64>, Vec<f64>), String> {
    let text = read_text(access, path)?;
    let mut t = Vec::new();
    let mut v = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let cols: Vec<&str> = line.split([',', ';', '\t']).map(|c| c.trim()).collect();
        let parsed: Option<Vec<f64>> = cols.iter().map(|c| c.parse::<f64>().ok()).collect();
        match parsed {
            None if t.is_empty() && i == 0 => continue, // header
            None => return Err(format!("line {}: `{}` is not two numbers", i + 1, crate::text::shorten(line, 60))),
            Some(p) if p.len() != 2 => return Err(format!("line {}: expected 2 columns (t, value), found {}", i + 1, p.len())),
            Some(p) => {
                if !p[0].is_finite() || !p[1].is_finite() {
                    return Err(format!("line {}: NaN or infinity", i + 1));
                }
                if let Some(&last) = t.last() {
                    if p[0] <= last {
                        return Err(format!("line {}: time must increase", i + 1));
                    }
                }
                t.push(p[0]);
                v.push(p[1]);
            }
        }
    }
    if t.len() < 2 {
        return Err("needs at least two rows".into());
    }
    Ok((t, v))
}
