//! Monitor histories: kept in memory for the run's result and streamed to
//! `histories.csv` and `result.h5` as the run goes.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use super::h5::{Attr, ParamAttr, ResultFile};
use super::snapshot::SnapshotWriter;
use crate::model::state::{StateReader, StateWriter};
use crate::model::DiskField;
use crate::model::StepError;
use crate::model::World;
use crate::scene::{Quantity, Side, Wave};

#[derive(Clone, Debug)]
pub enum Target {
    Disk(usize),
    Group(Vec<u32>),
    Global,
    /// A side's outcrop motion, evaluated at the row's time.
    Outcrop(Box<Outcrop>),
}

/// A side's input waves (already doubled into the outcrop motion), normal
/// and tangential.
#[derive(Clone, Debug)]
pub struct Outcrop {
    pub side: Side,
    pub normal: Option<Wave>,
    pub shear: Option<Wave>,
}

/// An acceleration column: the target's velocity at the last step, and
/// the change over the step just taken.
#[derive(Clone, Debug)]
struct Acceleration {
    column: usize,
    previous: f64,
    now: f64,
}

#[derive(Clone, Debug)]
pub struct MonitorPlan {
    pub name: String,
    pub target: Target,
    pub every: u64,
    pub quantities: Vec<Quantity>,
    pub per_disk_peaks: bool,
}

/// Running peak |value| of each disk of a group monitor.
#[derive(Clone, Debug)]
pub struct DiskPeaks {
    /// `monitor.quantity`
    pub name: String,
    pub disks: Vec<u32>,
    pub peak: Vec<f64>,
}

/// Where and how histories go to disk.
pub struct Sinks {
    pub csv: BufWriter<File>,
    pub csv_partial: PathBuf,
    pub csv_target: PathBuf,
    pub h5: ResultFile,
}

pub struct Recorder {
    pub names: Vec<String>,
    pub t: Vec<f64>,
    pub cols: Vec<Vec<f64>>,
    monitors: Vec<MonitorPlan>,
    /// (monitor, quantity) of each column.
    layout: Vec<(usize, Quantity)>,
    sinks: Option<Sinks>,
    pub disk_peaks: Vec<DiskPeaks>,
    /// (monitor, quantity) of each disk-peak table.
    peak_layout: Vec<(usize, Quantity)>,
    /// Rows in `histories.csv` so far, and in `result.h5`.
    csv_rows: usize,
    h5_rows: usize,
    last_flush: Instant,
    /// The acceleration columns of disk and group monitors, followed every step.
    accelerations: Vec<Acceleration>,
    /// Field snapshots (a scene's `snapshot` block).
    pub snapshots: Option<SnapshotWriter>,
}

/// Rows go to `histories.csv` at most this many rows or this long after
/// the last batch, so what a run has recorded is on disk within seconds.
const FLUSH_ROWS: usize = 16384;
const FLUSH_EVERY: Duration = Duration::from_secs(2);
/// Rows go to `result.h5` in batches of this many (one chunk of its
/// datasets, each batch one crash-atomic commit), and the rest at the
/// end: by count, never by the clock, so that the file's bytes are the
/// same from run to run (its layout follows its batches) and a resumed
/// run's are those of a run never stopped.
const H5_BATCH: usize = 1024;

fn write_err(path: &Path) -> impl Fn(std::io::Error) -> StepError + '_ {
    move |e| StepError::new(format!("cannot write {}: {e}", path.display()))
}

impl Recorder {
    pub fn new(monitors: Vec<MonitorPlan>, expected_rows: usize) -> Self {
        let mut names = Vec::new();
        let mut layout = Vec::new();
        for (m, mon) in monitors.iter().enumerate() {
            for &q in &mon.quantities {
                names.push(format!("{}.{}", mon.name, q.name()));
                layout.push((m, q));
            }
        }
        let cap = expected_rows.min(50_000_000 / names.len().max(1));
        let mut disk_peaks = Vec::new();
        let mut peak_layout = Vec::new();
        for (m, mon) in monitors.iter().enumerate() {
            if let (true, Target::Group(members)) = (mon.per_disk_peaks, &mon.target) {
                for &q in &mon.quantities {
                    disk_peaks.push(DiskPeaks {
                        name: format!("{}.{}", mon.name, q.name()),
                        disks: members.clone(),
                        peak: vec![0.0; members.len()],
                    });
                    peak_layout.push((m, q));
                }
            }
        }
        let accelerations = layout
            .iter()
            .enumerate()
            .filter(|(_, (m, q))| matches!(q, Quantity::Ax | Quantity::Ay) && !matches!(monitors[*m].target, Target::Outcrop(_)))
            .map(|(column, _)| Acceleration { column, previous: 0.0, now: 0.0 })
            .collect();
        Recorder {
            snapshots: None,
            accelerations,
            cols: names.iter().map(|_| Vec::with_capacity(cap)).collect(),
            names,
            t: Vec::with_capacity(cap),
            monitors,
            layout,
            sinks: None,
            disk_peaks,
            peak_layout,
            csv_rows: 0,
            h5_rows: 0,
            last_flush: Instant::now(),
        }
    }

    pub fn monitors(&self) -> &[MonitorPlan] {
        &self.monitors
    }

    /// Opens `histories.csv.partial` and `result.h5.partial` in `dir`.
    pub fn open_files(&mut self, dir: &Path, attrs: &[(String, Attr)], params: &[ParamAttr]) -> Result<(), String> {
        let (csv, csv_partial, csv_target) = self.new_csv(dir)?;
        let h5 = ResultFile::create(&dir.join("result.h5"), &self.names, attrs, params)?;
        self.sinks = Some(Sinks { csv, csv_partial, csv_target, h5 });
        if let Some(s) = &mut self.snapshots {
            s.open(dir)?;
        }
        Ok(())
    }

    /// Takes a snapshot if one is due at the state's time `t`.
    pub fn snapshot(&mut self, w: &World, t: f64) -> Result<(), StepError> {
        let Some(s) = &mut self.snapshots else { return Ok(()) };
        if !s.due(t, w.dt) {
            return Ok(());
        }
        // Each field once, for the `.vtu` and the HDF5 copy.
        let fields: Vec<(Quantity, Vec<f64>)> = s.plan.fields.iter().map(|&q| (q, super::snapshot::field(w, q))).collect();
        let k = s.write(w, t, &fields).map_err(StepError::new)?;
        if let Some(sinks) = &mut self.sinks {
            let d = &w.disks;
            let mut arrays: Vec<(&str, &[f64])> = vec![("x", &d.x), ("y", &d.y), ("r", &d.r)];
            arrays.extend(fields.iter().map(|(q, v)| (q.name(), v.as_slice())));
            sinks.h5.snapshot(k, t, &arrays).map_err(StepError::new)?;
        }
        Ok(())
    }

    /// Whether the step ending at `t` must leave the contact list's force
    /// records whole (a snapshot of the bonds reads them).
    pub fn needs_records(&self, t: f64, dt: f64) -> bool {
        self.snapshots.as_ref().is_some_and(|s| s.needs_records(t, dt))
    }

    pub fn due(&self, step: u64) -> bool {
        self.monitors.iter().any(|m| step.is_multiple_of(m.every))
    }

    /// Records the state after the step that is ending (`w.step + 1`).
    pub fn record(&mut self, w: &World) -> Result<(), StepError> {
        let step = w.step + 1;
        for a in &mut self.accelerations {
            let (m, q) = self.layout[a.column];
            let v = velocity_along(w, &self.monitors[m].target, q);
            a.now = (v - a.previous) / w.dt;
            a.previous = v;
        }
        if !self.due(step) {
            return Ok(());
        }
        self.push_row(w, step, w.t + w.dt)
    }

    /// Records the initial state at t = 0.
    pub fn record_initial(&mut self, w: &World) -> Result<(), StepError> {
        for a in &mut self.accelerations {
            let (m, q) = self.layout[a.column];
            a.previous = velocity_along(w, &self.monitors[m].target, q);
            a.now = 0.0;
        }
        self.push_row(w, 0, w.t)
    }

    fn push_row(&mut self, w: &World, step: u64, t: f64) -> Result<(), StepError> {
        self.t.push(t);
        let mut energy_cache: Option<(f64, f64)> = None;
        for (c, &(m, q)) in self.layout.iter().enumerate() {
            let mon = &self.monitors[m];
            // NaN marks "not recorded in this row"; a recorded value must be finite.
            let v = if !step.is_multiple_of(mon.every) {
                f64::NAN
            } else {
                let v = match self.accelerations.iter().find(|a| a.column == c) {
                    Some(a) => a.now,
                    None => value(w, &mon.target, q, t, &mut energy_cache),
                };
                if !v.is_finite() {
                    self.t.pop();
                    for col in self.cols.iter_mut().take(c) {
                        col.pop();
                    }
                    // Name the step, the time and a disk as the watch does: the
                    // first non-finite disk, else the fastest one.
                    use crate::model::step_error::{fastest_disk, unstable};
                    let why = format!("and monitor {} is not finite", self.names[c]);
                    return Err(match fastest_disk(w) {
                        Some((k, _)) => unstable(w, k, &why),
                        None => StepError::new(format!("the run went unstable at step {step}: monitor {} is not finite", self.names[c])),
                    });
                }
                v
            };
            self.cols[c].push(v);
        }
        for (p, &(m, q)) in self.disk_peaks.iter_mut().zip(&self.peak_layout) {
            if step.is_multiple_of(self.monitors[m].every) {
                for (k, &d) in p.disks.iter().enumerate() {
                    let v = value(w, &Target::Disk(d as usize), q, t, &mut energy_cache).abs();
                    if v > p.peak[k] {
                        p.peak[k] = v;
                    }
                }
            }
        }
        if self.t.len() - self.csv_rows >= FLUSH_ROWS || self.last_flush.elapsed() > FLUSH_EVERY {
            self.flush_csv()?;
        }
        if self.t.len() - self.h5_rows >= H5_BATCH {
            self.flush_h5(self.h5_rows + H5_BATCH)?;
        }
        Ok(())
    }

    /// Writes every row not yet in `histories.csv` and flushes it.
    pub fn flush_csv(&mut self) -> Result<(), StepError> {
        self.last_flush = Instant::now();
        let Some(s) = &mut self.sinks else {
            self.csv_rows = self.t.len();
            return Ok(());
        };
        write_rows(&mut s.csv, &self.t, &self.cols, self.csv_rows..self.t.len()).map_err(write_err(&s.csv_partial))?;
        s.csv.flush().map_err(write_err(&s.csv_partial))?;
        self.csv_rows = self.t.len();
        Ok(())
    }

    /// Appends the rows up to `end` to `result.h5` in one commit.
    fn flush_h5(&mut self, end: usize) -> Result<(), StepError> {
        let a = self.h5_rows;
        self.h5_rows = end;
        let Some(s) = &mut self.sinks else { return Ok(()) };
        let cols: Vec<&[f64]> = self.cols.iter().map(|c| &c[a..end]).collect();
        s.h5.append(&self.t[a..end], &cols).map_err(StepError::new)
    }

    /// Writes every row not yet on disk (CSV flushed, HDF5 appended).
    pub fn flush(&mut self) -> Result<(), StepError> {
        self.flush_csv()?;
        self.flush_h5(self.t.len())
    }

    /// Completes the files (final particles into HDF5), still under their
    /// partial names: returns the (partial, final) pairs, for the run to
    /// rename once all its outputs are complete (io::commit_outputs).
    pub fn finish(&mut self, w: &World, attrs: &[(String, Attr)], complete: bool) -> Result<Vec<(PathBuf, PathBuf)>, StepError> {
        self.flush()?;
        let pvd = match &mut self.snapshots {
            Some(s) => s.outputs().map_err(StepError::new)?,
            None => Vec::new(),
        };
        let Some(s) = self.sinks.take() else {
            return Ok(Vec::new());
        };
        let Sinks { csv, csv_partial, csv_target, h5 } = s;
        let file = csv.into_inner().map_err(|e| write_err(&csv_partial)(e.into_error()))?;
        file.sync_all().map_err(write_err(&csv_partial))?;
        let d = &w.disks;
        let p = super::h5::FinalParticles { x: &d.x, y: &d.y, r: &d.r, vx: &d.vx, vy: &d.vy };
        let h5 = h5.finish(&p, attrs, complete).map_err(StepError::new)?;
        Ok([(csv_partial, csv_target), h5].into_iter().chain(pvd).collect())
    }

    /// The recorder's state for a checkpoint: its rows, peaks, the
    /// acceleration columns' last velocities and the snapshots taken; the
    /// HDF5 file as it is on disk (each commit leaves it whole) comes too,
    /// since the rows not yet in it are in memory.
    pub fn save_state(&mut self, w: &mut StateWriter) -> Result<(), String> {
        w.section("recorder");
        w.values(&self.t);
        w.value(self.cols.len() as u64);
        for c in &self.cols {
            w.values(c);
        }
        for p in &self.disk_peaks {
            w.values(&p.peak);
        }
        for a in &self.accelerations {
            w.value(a.previous);
            w.value(a.now);
        }
        w.value(self.h5_rows as u64);
        match &mut self.snapshots {
            Some(s) => {
                // The checkpoint names snapshot files: they are on disk first.
                s.settle()?;
                s.save_state(w)
            }
            None => w.value(0u64),
        }
        match &self.sinks {
            Some(s) => w.values(&std::fs::read(s.h5.partial()).map_err(|e| format!("cannot read {}: {e}", s.h5.partial().display()))?),
            None => w.values::<u8>(&[]),
        }
        Ok(())
    }

    /// Reads a state saved by `save_state` and, with a folder, puts the
    /// partial files back as they were then: `histories.csv.partial` made
    /// again from the rows, `result.h5.partial` from the saved bytes.
    pub fn restore_state(&mut self, r: &mut StateReader, dir: Option<&Path>) -> Result<(), String> {
        r.section("recorder")?;
        self.t = r.values()?;
        let n = r.value::<u64>()?;
        if n != self.cols.len() as u64 {
            return Err(format!("{n} history columns saved, the scene has {}", self.cols.len()));
        }
        for c in self.cols.iter_mut() {
            *c = r.values_of(self.t.len(), "a history column")?;
        }
        for p in self.disk_peaks.iter_mut() {
            r.fill(&mut p.peak, "per-disk peaks")?;
        }
        for a in self.accelerations.iter_mut() {
            a.previous = r.value()?;
            a.now = r.value()?;
        }
        self.h5_rows = r.value::<u64>()? as usize;
        if self.h5_rows > self.t.len() {
            return Err(format!("{} rows in result.h5 of {} recorded", self.h5_rows, self.t.len()));
        }
        match &mut self.snapshots {
            Some(s) => s.restore_state(r)?,
            None => {
                if r.value::<u64>()? != 0 {
                    return Err("snapshots saved for a scene without a snapshot block".into());
                }
            }
        }
        let h5: Vec<u8> = r.values()?;
        let Some(dir) = dir else { return Ok(()) };
        let (mut csv, csv_partial, csv_target) = self.new_csv(dir)?;
        write_rows(&mut csv, &self.t, &self.cols, 0..self.t.len()).map_err(|e| format!("cannot write {}: {e}", csv_partial.display()))?;
        csv.flush().map_err(|e| format!("cannot write {}: {e}", csv_partial.display()))?;
        self.csv_rows = self.t.len();
        let h5 = ResultFile::reopen(&dir.join("result.h5"), &self.names, &h5)?;
        self.sinks = Some(Sinks { csv, csv_partial, csv_target, h5 });
        if let Some(s) = &mut self.snapshots {
            s.reopen(dir)?;
        }
        Ok(())
    }

    /// `dir/histories.csv.partial` with its header: the writer, its
    /// partial name and its final one.
    fn new_csv(&self, dir: &Path) -> Result<(BufWriter<File>, PathBuf, PathBuf), String> {
        let target = dir.join("histories.csv");
        let partial = super::commit::partial_name(&target);
        let mut csv =
            BufWriter::new(super::commit::create_fresh(&partial).map_err(|e| format!("cannot create {}: {e}", partial.display()))?);
        super::csv_text::write_histories_header(&mut csv, &self.names).map_err(|e| e.to_string())?;
        Ok((csv, partial, target))
    }

    /// Each column's peak and the per-disk peak tables, for the summary.
    pub fn peaks(&self) -> super::summary::Peaks<'_> {
        super::summary::Peaks {
            columns: self
                .names
                .iter()
                .enumerate()
                .map(|(k, n)| {
                    let (peak, t) = self.peak(k);
                    (n.as_str(), peak, t)
                })
                .collect(),
            disks: self.disk_peaks.iter().map(|p| (p.name.as_str(), p.disks.as_slice(), p.peak.as_slice())).collect(),
        }
    }

    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.names.iter().position(|n| n == name).map(|k| self.cols[k].as_slice())
    }

    /// Peak absolute value of a column and its time.
    pub fn peak(&self, col: usize) -> (f64, f64) {
        let mut best = (0.0, 0.0);
        for (k, v) in self.cols[col].iter().enumerate() {
            if v.is_finite() && v.abs() > best.0 {
                best = (v.abs(), self.t[k]);
            }
        }
        best
    }
}

/// How many cracks (of `mode`, any: `None`) the whole model has, or a
/// group (a crack with either disk in it; its members ascending).
fn cracks_of(w: &World, target: &Target, mode: Option<crate::model::contacts::BreakMode>) -> f64 {
    let of_mode = w.cracks.iter().filter(|c| mode.is_none_or(|m| c.mode == m));
    match target {
        Target::Group(members) => {
            of_mode.filter(|c| members.binary_search(&c.i).is_ok() || members.binary_search(&c.j).is_ok()).count() as f64
        }
        _ => of_mode.count() as f64,
    }
}

/// Rows `rows` as CSV lines (a value not recorded in a row is left empty).
fn write_rows(out: &mut impl Write, t: &[f64], cols: &[Vec<f64>], rows: std::ops::Range<usize>) -> std::io::Result<()> {
    super::csv_text::write_histories_rows(out, t, cols, rows)
}

/// The velocity whose change an acceleration column records (`ax`: vx).
fn velocity_along(w: &World, target: &Target, q: Quantity) -> f64 {
    let along = if q == Quantity::Ax { Quantity::Disk(DiskField::Vx) } else { Quantity::Disk(DiskField::Vy) };
    value(w, target, along, w.t, &mut None)
}

/// `q` of `target` at time `t` (the time matters to an outcrop target only).
fn value(w: &World, target: &Target, q: Quantity, t: f64, energy: &mut Option<(f64, f64)>) -> f64 {
    if let Quantity::Cracks(mode) = q {
        return cracks_of(w, target, mode);
    }
    let d = &w.disks;
    let one = |k: usize| q.disk_field().map_or(f64::NAN, |f| d.field(f, k));
    match target {
        Target::Disk(k) => one(*k),
        Target::Group(members) => {
            let s: f64 = members.iter().map(|&k| one(k as usize)).sum();
            if matches!(q, Quantity::Disk(DiskField::Fx | DiskField::Fy)) {
                s
            } else {
                s / members.len() as f64
            }
        }
        Target::Outcrop(o) => {
            let of = |f: &dyn Fn(&Wave) -> f64| {
                let at = |w: &Option<Wave>| w.as_ref().map(f).unwrap_or(0.0);
                o.side.input_frame(at(&o.normal), at(&o.shear))
            };
            match q {
                Quantity::Disk(f @ (DiskField::Vx | DiskField::Vy)) => of(&|w| w.value(t))[(f == DiskField::Vy) as usize],
                Quantity::Ax | Quantity::Ay => of(&|w| w.derivative(t))[(q == Quantity::Ay) as usize],
                Quantity::Disk(f @ (DiskField::Ux | DiskField::Uy)) => of(&|w| w.integral(t))[(f == DiskField::Uy) as usize],
                _ => f64::NAN,
            }
        }
        Target::Global => {
            let (ke, se) = *energy.get_or_insert_with(|| (w.disks.kinetic_energy(), w.strain_energy_half_step()));
            let books = || w.books.as_ref();
            match q {
                Quantity::Kinetic => ke,
                Quantity::Strain => se,
                Quantity::Book(term) => books().map_or(f64::NAN, |b| b.total(term)),
                Quantity::Input => books().map_or(f64::NAN, |b| b.input()),
                Quantity::Balance => books().map_or(f64::NAN, |b| b.balance(ke, se)),
                _ => ke + se,
            }
        }
    }
}
