//! `snapshot { every = T | at = (t1, t2, ...)  fields = vx, vy, ...  bonds = true  cracks = true }`:
//! the disks' fields for ParaView (`.vtu` files and a `.pvd` series in
//! the run's folder) and under `/snapshots` in `result.h5`.

use super::Checker;
use crate::diag::Diag;
use crate::lang::ast::Block;
use crate::lang::fields::{keyword, number, Fields};
use crate::lang::units::Dim;
use crate::lang::value::ValueKind;
use crate::model::DiskField;
use crate::scene::{Quantity, Snapshot, SnapshotTimes};

const FIELDS: &[&str] = &["vx", "vy", "ux", "uy", "fx", "fy", "spin", "omega"];

/// Most snapshots a run may take (each is a file of every disk).
const MAX_SNAPSHOTS: f64 = 100_000.0;

impl Checker {
    pub(super) fn snapshot(&self, b: &Block, duration: f64) -> Result<Snapshot, Diag> {
        let mut f = Fields::new(b, &self.env, "the snapshot block")?;
        let every = f.value("every")?;
        let at = f.value("at")?;
        let times = match (every, at) {
            (Some(e), None) => {
                let t = number(&e, Dim::TIME, "every")?;
                if t <= 0.0 {
                    return Err(Diag::at(e.span, "`every` must be a positive time"));
                }
                if duration / t > MAX_SNAPSHOTS {
                    return Err(Diag::at(
                        e.span,
                        format!("every {t} s over a {duration} s run is {:.0} snapshots, over the limit of {MAX_SNAPSHOTS}", duration / t),
                    ));
                }
                SnapshotTimes::Every(t)
            }
            (None, Some(a)) => {
                let items = match &a.kind {
                    ValueKind::Tuple(items) => items.clone(),
                    _ => vec![a.clone()],
                };
                let mut ts = Vec::with_capacity(items.len());
                for it in &items {
                    let t = number(it, Dim::TIME, "a snapshot time")?;
                    if t < 0.0 || ts.last().is_some_and(|&l| t <= l) {
                        return Err(Diag::at(it.span, "snapshot times are increasing and not negative"));
                    }
                    if t > duration {
                        return Err(Diag::at(
                            it.span,
                            format!("a snapshot at {t} s is after the run's end ({duration} s): it would never be taken"),
                        ));
                    }
                    ts.push(t);
                }
                SnapshotTimes::At(ts)
            }
            (Some(_), Some(a)) => return Err(Diag::at(a.span, "a snapshot block takes `every` or `at`, not both")),
            (None, None) => return Err(Diag::at(b.span, "a snapshot block needs `every = T` or `at = (t1, t2, ...)`")),
        };
        let fields = match f.list("fields")? {
            None => vec![Quantity::Disk(DiskField::Vx), Quantity::Disk(DiskField::Vy)],
            Some(list) => {
                let mut out = Vec::new();
                for v in &list {
                    let q = match keyword(v, FIELDS, "snapshot field")?.as_str() {
                        "omega" => Quantity::Disk(DiskField::Spin),
                        k => Quantity::parse(k).unwrap(),
                    };
                    if out.contains(&q) {
                        return Err(Diag::at(v.span, format!("`{}` is given twice", q.name())));
                    }
                    out.push(q);
                }
                out
            }
        };
        let bonds = f.boolean("bonds", false)?;
        let cracks = f.boolean("cracks", false)?;
        f.finish(&["every", "at", "fields", "bonds", "cracks"])?;
        Ok(Snapshot { times, fields, bonds, cracks, span: b.span })
    }
}
