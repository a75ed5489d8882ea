//! Field snapshots for ParaView: one `.vtu` (VTK XML unstructured grid)
//! per snapshot, the disks as points with their radius and the chosen
//! fields as point data and their pack and material as cell data (one
//! vertex cell a disk), collected in a `.pvd` time series; the same fields
//! go into `result.h5` under `/snapshots/NNNN`. With `bonds = true`, the
//! intact bonds as lines with their force, `bonds_NNNN.vtu` in `bonds.pvd`;
//! with `cracks = true`, the cracks so far as lines with their time and
//! mode, `cracks_NNNN.vtu` in `cracks.pvd`.
//!
//! Arrays are written as raw appended binary (`<AppendedData
//! encoding="raw">`, a UInt64 byte count before each array), which
//! ParaView's reader takes, at a fraction of ASCII's size and time. Each `.vtu`
//! is written under a temporary name and renamed, so none is ever half
//! there; the `.pvd` is the run's: it goes in with the run's other outputs
//! (`snapshots.pvd.partial` until then).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::model::World;
use crate::scene::{Quantity, Snapshot};

/// A field's values, disk by disk.
pub fn field(w: &World, q: Quantity) -> Vec<f64> {
    // A snapshot's fields are per-disk quantities (the checker's rule).
    let f = q.disk_field().unwrap_or(crate::model::DiskField::Spin);
    (0..w.disks.len()).map(|k| w.disks.field(f, k)).collect()
}

/// Appended raw data: each array's byte count (UInt64) and its bytes,
/// one after the other; a DataArray names its offset into it.
#[derive(Default)]
struct Appended {
    bytes: Vec<u8>,
}

impl Appended {
    /// Adds an array, returning its offset.
    fn add<T: Copy, const N: usize>(&mut self, values: impl ExactSizeIterator<Item = T>, to_bytes: impl Fn(T) -> [u8; N]) -> usize {
        let offset = self.bytes.len();
        // Room first: a million disks' arrays grown by doubling cost more
        // than writing them.
        self.bytes.reserve(8 + values.len() * N);
        self.bytes.extend_from_slice(&((values.len() * N) as u64).to_le_bytes());
        for v in values {
            self.bytes.extend_from_slice(&to_bytes(v));
        }
        offset
    }
}

/// The `.vtu` of the world's disks and `fields` (their values, disk by
/// disk): XML, then the arrays as raw appended binary (no base64: half the
/// time and a quarter less size).
pub fn vtu(w: &World, fields: &[(Quantity, Vec<f64>)], t: f64, packs: &[usize]) -> VtuBytes {
    let d = &w.disks;
    let n = d.len();
    let mut data = Appended::default();
    let f64s = |data: &mut Appended, v: &[f64]| data.add(v.iter().copied(), f64::to_le_bytes);
    let points = data.add(
        (0..3 * n).map(|i| {
            if i % 3 == 0 {
                d.x[i / 3]
            } else if i % 3 == 1 {
                d.y[i / 3]
            } else {
                0.0
            }
        }),
        f64::to_le_bytes,
    );
    let radius = f64s(&mut data, &d.r);
    let field_offsets: Vec<usize> = fields.iter().map(|(_, v)| f64s(&mut data, v)).collect();
    let material = data.add(d.material.iter().map(|&m| m as i32), i32::to_le_bytes);
    // Disks are built pack by pack: pack k holds the next packs[k] of them.
    let pack_of = packs.iter().enumerate().flat_map(|(k, &n)| std::iter::repeat_n(k as i32, n)).chain(std::iter::repeat(-1)).take(n);
    let pack = data.add(ExactLen(pack_of, n), i32::to_le_bytes);
    // Disk numbers as Int32: a model stays below 2^31 disks (assembly::size).
    let connectivity = data.add((0..n).map(|k| k as i32), i32::to_le_bytes);
    let offsets = data.add((0..n).map(|k| k as i32 + 1), i32::to_le_bytes);
    let types = data.add(std::iter::repeat_n(1u8, n), |x: u8| [x]); // VTK_VERTEX
    let mut xml = String::from("<PointData Scalars=\"radius\">\n");
    let _ = writeln!(xml, r#"<DataArray type="Float64" Name="radius" format="appended" offset="{radius}"/>"#);
    for ((q, _), off) in fields.iter().zip(&field_offsets) {
        let _ = writeln!(xml, r#"<DataArray type="Float64" Name="{}" format="appended" offset="{off}"/>"#, q.name());
    }
    xml.push_str("</PointData>\n");
    let _ = writeln!(
        xml,
        r#"<CellData Scalars="material"><DataArray type="Int32" Name="material" format="appended" offset="{material}"/><DataArray type="Int32" Name="pack" format="appended" offset="{pack}"/></CellData>"#
    );
    let grid = Grid { t, points: (n, points), cells: (n, [connectivity, offsets, types]) };
    grid.file(&xml, data)
}

/// Bytes one snapshot writes, the `.vtu` files and the copy in `result.h5`
/// together, for a model of `disks` disks and `bonds` bonds with `fields`
/// fields: per disk its point (24 B), radius, material, pack, cell (13 B)
/// and fields in the `.vtu`, and its x, y, r and fields in the HDF5 copy;
/// with `bonds = true` a second `.vtu` of the points and a line a bond
/// (45 B). Each file's XML adds a few kB at most.
pub fn snapshot_bytes(disks: usize, bonds: usize, fields: usize, with_bonds: bool, with_cracks: bool) -> f64 {
    let (n, m, f) = (disks as f64, bonds as f64, fields as f64);
    let disk_files = n * (24.0 + 8.0 + 8.0 * f + 4.0 + 4.0 + 13.0) + n * (24.0 + 8.0 * f) + 4096.0;
    let bond_file = if with_bonds { 24.0 * n + 45.0 * m + 4096.0 } else { 0.0 };
    // At most every bond a crack: two points (48 B), a line (13 B), its
    // time and mode (12 B).
    let crack_file = if with_cracks { 73.0 * m + 4096.0 } else { 0.0 };
    disk_files + bond_file + crack_file
}

/// A `.vtu` in its parts: the XML, the appended data, and `TAIL` (written
/// one after the other: joined, a million disks' data would be copied once
/// more).
pub struct VtuBytes {
    pub head: Vec<u8>,
    pub data: Vec<u8>,
}

const TAIL: &[u8] = b"\n</AppendedData>\n</VTKFile>\n";

/// An unstructured grid's `.vtu`: its time, its points (count, offset of
/// their coordinates) and cells (count, offsets of connectivity, offsets
/// and types) in the appended data, around the data sections' XML.
struct Grid {
    t: f64,
    points: (usize, usize),
    cells: (usize, [usize; 3]),
}

impl Grid {
    fn file(&self, data_xml: &str, data: Appended) -> VtuBytes {
        let (t, (n, points), (m, [connectivity, offsets, types])) = (self.t, self.points, self.cells);
        let mut s = String::new();
        let _ = writeln!(s, r#"<?xml version="1.0"?>"#);
        let _ = writeln!(s, r#"<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt64">"#);
        let _ = writeln!(s, "<UnstructuredGrid>");
        let _ = writeln!(
            s,
            r#"<FieldData><DataArray type="Float64" Name="TimeValue" NumberOfTuples="1" format="ascii">{t:e}</DataArray></FieldData>"#
        );
        let _ = writeln!(s, r#"<Piece NumberOfPoints="{n}" NumberOfCells="{m}">"#);
        let _ = writeln!(
            s,
            r#"<Points><DataArray type="Float64" Name="points" NumberOfComponents="3" format="appended" offset="{points}"/></Points>"#
        );
        s.push_str(data_xml);
        let _ = writeln!(s, "<Cells>");
        let _ = writeln!(s, r#"<DataArray type="Int32" Name="connectivity" format="appended" offset="{connectivity}"/>"#);
        let _ = writeln!(s, r#"<DataArray type="Int32" Name="offsets" format="appended" offset="{offsets}"/>"#);
        let _ = writeln!(s, r#"<DataArray type="UInt8" Name="types" format="appended" offset="{types}"/>"#);
        let _ = writeln!(s, "</Cells>\n</Piece>\n</UnstructuredGrid>");
        s.push_str("<AppendedData encoding=\"raw\">\n_");
        VtuBytes { head: s.into_bytes(), data: data.bytes }
    }
}

/// An iterator of known length (for `Appended::add`).
struct ExactLen<I>(I, usize);
impl<I: Iterator> Iterator for ExactLen<I> {
    type Item = I::Item;
    fn next(&mut self) -> Option<I::Item> {
        self.0.next()
    }
    fn size_hint(&self) -> (usize, Option<usize>) {
        (self.1, Some(self.1))
    }
}
impl<I: Iterator> ExactSizeIterator for ExactLen<I> {}

/// The `.vtu` of the intact bonds: the disks' centres as points, a line
/// cell a bond, with cell data `force` (the bond contact's force on its
/// second disk, N) and `normal_force` (that force along the line from the
/// first disk to the second: positive in compression). Read from the
/// contact list's force records, which must be the step's.
pub fn bonds_vtu(w: &World, t: f64) -> VtuBytes {
    let (d, c, b) = (&w.disks, &w.contacts, &w.bonds);
    let n = d.len();
    let intact: Vec<usize> = (0..b.len()).filter(|&k| !b.broken[k]).collect();
    let m = intact.len();
    let mut data = Appended::default();
    let points = data.add((0..3 * n).map(|i| [d.x[i / 3], d.y[i / 3], 0.0][i % 3]), f64::to_le_bytes);
    let force = data.add(ExactLen(intact.iter().flat_map(|&k| [c.bonded_out[k][0], c.bonded_out[k][1], 0.0]), 3 * m), f64::to_le_bytes);
    let normal = data.add(
        intact.iter().map(|&k| {
            let (i, j) = (c.i[k] as usize, c.j[k] as usize);
            let (dx, dy) = crate::model::period::separation(w.period.as_ref(), d.x[j] - d.x[i], d.y[j] - d.y[i]);
            let len = dx.hypot(dy).max(f64::MIN_POSITIVE);
            (c.bonded_out[k][0] * dx + c.bonded_out[k][1] * dy) / len
        }),
        f64::to_le_bytes,
    );
    let connectivity = data.add(ExactLen(intact.iter().flat_map(|&k| [c.i[k] as i32, c.j[k] as i32]), 2 * m), i32::to_le_bytes);
    let offsets = data.add((0..m).map(|k| 2 * k as i32 + 2), i32::to_le_bytes);
    let types = data.add(std::iter::repeat_n(3u8, m), |x: u8| [x]); // VTK_LINE
    let mut xml = String::from("<CellData Scalars=\"normal_force\" Vectors=\"force\">\n");
    let _ = writeln!(xml, r#"<DataArray type="Float64" Name="force" NumberOfComponents="3" format="appended" offset="{force}"/>"#);
    let _ = writeln!(xml, r#"<DataArray type="Float64" Name="normal_force" format="appended" offset="{normal}"/>"#);
    xml.push_str("</CellData>\n");
    Grid { t, points: (n, points), cells: (m, [connectivity, offsets, types]) }.file(&xml, data)
}

/// The `.vtu` of the cracks so far: each a line between its two disks'
/// centres as they are now (two points a crack), with cell data `time`
/// (when it broke, s) and `mode` (1 tension, 2 shear).
pub fn cracks_vtu(w: &World, t: f64) -> VtuBytes {
    let (d, cracks) = (&w.disks, &w.cracks);
    let m = cracks.len();
    let mut data = Appended::default();
    let ends = |c: &crate::model::cracks::Crack| {
        let (i, j) = (c.i as usize, c.j as usize);
        [d.x[i], d.y[i], 0.0, d.x[j], d.y[j], 0.0]
    };
    let points = data.add(ExactLen(cracks.iter().flat_map(ends), 6 * m), f64::to_le_bytes);
    let time = data.add(cracks.iter().map(|c| c.t), f64::to_le_bytes);
    let mode = data.add(cracks.iter().map(|c| c.mode.mark() as i32), i32::to_le_bytes);
    let connectivity = data.add(0..2 * m as i32, i32::to_le_bytes);
    let offsets = data.add((0..m).map(|k| 2 * k as i32 + 2), i32::to_le_bytes);
    let types = data.add(std::iter::repeat_n(3u8, m), |x: u8| [x]); // VTK_LINE
    let mut xml = String::from("<CellData Scalars=\"mode\">\n");
    let _ = writeln!(xml, r#"<DataArray type="Float64" Name="time" format="appended" offset="{time}"/>"#);
    let _ = writeln!(xml, r#"<DataArray type="Int32" Name="mode" format="appended" offset="{mode}"/>"#);
    xml.push_str("</CellData>\n");
    Grid { t, points: (2 * m, points), cells: (m, [connectivity, offsets, types]) }.file(&xml, data)
}

/// The `.pvd` collection of snapshots `(time, file name)`.
pub fn pvd(entries: &[(f64, String)]) -> String {
    let mut s =
        String::from("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n<Collection>\n");
    for (t, f) in entries {
        let _ = writeln!(s, r#"<DataSet timestep="{t:e}" group="" part="0" file="{f}"/>"#);
    }
    s.push_str("</Collection>\n</VTKFile>\n");
    s
}

/// Writes snapshot files into a run's folder as the run goes.
pub struct SnapshotWriter {
    pub plan: Snapshot,
    /// The next snapshot's number.
    pub next: usize,
    dir: Option<PathBuf>,
    entries: Vec<(f64, String)>,
    /// Disks per pack, in build order (the `pack` cell data).
    packs: Vec<usize>,
    /// Writes the files while the run goes on (a million disks' `.vtu` is
    /// 70 MB, whose write would otherwise stall the step).
    background: Option<Background>,
}

/// A thread writing snapshot files in order, at most one waiting: the
/// files of a run are on disk once `wait` returns.
struct Background {
    jobs: std::sync::mpsc::SyncSender<(PathBuf, VtuBytes)>,
    thread: std::thread::JoinHandle<Result<(), String>>,
}

impl Background {
    fn start() -> Self {
        let (jobs, queue) = std::sync::mpsc::sync_channel::<(PathBuf, VtuBytes)>(1);
        let thread = std::thread::spawn(move || {
            for (target, bytes) in queue {
                write_renamed(&target, &bytes)?;
            }
            Ok(())
        });
        Background { jobs, thread }
    }
    /// Waits until every file handed over is written.
    fn finish(self) -> Result<(), String> {
        drop(self.jobs);
        self.thread.join().map_err(|_| "the snapshot writer stopped".to_string())?
    }
}

impl SnapshotWriter {
    pub fn new(plan: Snapshot, packs: Vec<usize>) -> Self {
        SnapshotWriter { plan, next: 0, dir: None, entries: Vec::new(), packs, background: None }
    }

    /// Whether the step ending at `t` takes a snapshot that reads the
    /// contact list's force records (bonds), which the step must then keep.
    pub fn needs_records(&self, t: f64, dt: f64) -> bool {
        self.plan.bonds && self.due(t, dt)
    }

    /// Snapshots go to `dir/snapshots/`.
    pub fn open(&mut self, dir: &Path) -> Result<(), String> {
        let d = dir.join("snapshots");
        std::fs::create_dir_all(&d).map_err(|e| format!("cannot create {}: {e}", d.display()))?;
        self.dir = Some(dir.to_path_buf());
        Ok(())
    }

    /// Whether the state at time `t` is due (the next snapshot time reached).
    pub fn due(&self, t: f64, dt: f64) -> bool {
        self.plan.times.time(self.next).is_some_and(|ts| t >= ts - 0.5 * dt)
    }

    /// Writes the `.vtu` of snapshot `self.next` (if the run has a folder)
    /// with `fields` (the plan's, their values) and counts it; returns its number.
    pub fn write(&mut self, w: &World, t: f64, fields: &[(Quantity, Vec<f64>)]) -> Result<usize, String> {
        let k = self.next;
        self.next += 1;
        let Some(dir) = self.dir.clone() else { return Ok(k) };
        let name = format!("snapshot_{k:04}.vtu");
        // Handed to the writer thread, which writes each under a temporary
        // name and renames it: a snapshot is whole or absent.
        self.hand_over(dir.join("snapshots").join(&name), vtu(w, fields, t, &self.packs))?;
        self.entries.push((t, format!("snapshots/{name}")));
        if self.plan.bonds {
            self.hand_over(dir.join("snapshots").join(bonds_name(&name)), bonds_vtu(w, t))?;
        }
        if self.plan.cracks {
            self.hand_over(dir.join("snapshots").join(cracks_name(&name)), cracks_vtu(w, t))?;
        }
        // The collections (`.pvd`) are written at the end and with each
        // checkpoint, not here: rewritten whole and synced a snapshot, they
        // made a run of n snapshots cost n^2 (600 snapshots of 80 disks took
        // 18 s).
        Ok(k)
    }

    /// A file for the writer thread (started at the first).
    fn hand_over(&mut self, target: PathBuf, bytes: VtuBytes) -> Result<(), String> {
        let b = self.background.get_or_insert_with(Background::start);
        if b.jobs.send((target, bytes)).is_err() {
            // The thread ended on an error: its message.
            return self.wait();
        }
        Ok(())
    }

    /// Waits until every snapshot taken is on disk (before a checkpoint
    /// and at the end); the writer's error, if it had one.
    pub fn wait(&mut self) -> Result<(), String> {
        match self.background.take() {
            Some(b) => b.finish(),
            None => Ok(()),
        }
    }

    /// Every snapshot taken on disk and the collections so far under their
    /// partial names (before a checkpoint, which names them).
    pub fn settle(&mut self) -> Result<(), String> {
        self.wait()?;
        match self.dir.clone() {
            Some(dir) if !self.entries.is_empty() => self.write_collections(&dir),
            _ => Ok(()),
        }
    }

    /// The snapshots taken (checkpoints).
    pub fn save_state(&self, w: &mut crate::model::state::StateWriter) {
        w.value(self.next as u64);
        w.value(self.entries.len() as u64);
        for (t, name) in &self.entries {
            w.value(*t);
            w.text(name);
        }
    }
    pub fn restore_state(&mut self, r: &mut crate::model::state::StateReader) -> Result<(), String> {
        self.next = r.value::<u64>()? as usize;
        let n = r.value::<u64>()?;
        if n > self.next as u64 {
            return Err(format!("{n} snapshot files of {} snapshots", self.next));
        }
        self.entries = (0..n).map(|_| Ok((r.value()?, r.text()?))).collect::<Result<_, String>>()?;
        Ok(())
    }

    /// Back in a run's folder at resume: the files of snapshots taken
    /// after the checkpoint (by the run that went on) are taken again,
    /// and the collections are the checkpoint's.
    pub fn reopen(&mut self, dir: &Path) -> Result<(), String> {
        self.open(dir)?;
        if !self.entries.is_empty() {
            self.write_collections(dir)?;
        }
        Ok(())
    }

    fn collections(&self) -> Vec<(&'static str, Vec<(f64, String)>)> {
        let mut out = vec![("snapshots.pvd", self.entries.clone())];
        if self.plan.bonds {
            out.push(("bonds.pvd", self.entries.iter().map(|(t, f)| (*t, bonds_name(f))).collect()));
        }
        if self.plan.cracks {
            out.push(("cracks.pvd", self.entries.iter().map(|(t, f)| (*t, cracks_name(f))).collect()));
        }
        out
    }

    fn write_collections(&self, dir: &Path) -> Result<(), String> {
        for (name, entries) in self.collections() {
            super::commit::write_atomic(&super::commit::partial_name(&dir.join(name)), &pvd(&entries))?;
        }
        Ok(())
    }

    /// The collections' (partial, final) pairs, for the run's commit,
    /// once every snapshot file is written.
    pub fn outputs(&mut self) -> Result<Vec<(PathBuf, PathBuf)>, String> {
        self.settle()?;
        let Some(dir) = self.dir.as_ref().filter(|_| !self.entries.is_empty()) else { return Ok(Vec::new()) };
        Ok(self.collections().into_iter().map(|(name, _)| (super::commit::partial_name(&dir.join(name)), dir.join(name))).collect())
    }
}

/// `snapshot_0003.vtu` -> `bonds_0003.vtu` (in a path too).
fn bonds_name(snapshot: &str) -> String {
    snapshot.replace("snapshot_", "bonds_")
}

fn cracks_name(snapshot: &str) -> String {
    snapshot.replace("snapshot_", "cracks_")
}

/// Written under a temporary name and renamed, not synced: a snapshot is
/// whole or absent, and the collection naming it is committed (synced) at
/// the end; a sync per snapshot cost a 1 000 000-disk run a tenth of its time.
fn write_renamed(target: &Path, file: &VtuBytes) -> Result<(), String> {
    let tmp = super::commit::partial_name(target);
    let write = || -> std::io::Result<()> {
        use std::io::Write;
        let mut f = super::commit::create_fresh(&tmp)?;
        for part in [&file.head[..], &file.data, TAIL] {
            f.write_all(part)?;
        }
        Ok(())
    };
    write().map_err(|e| format!("cannot write {}: {e}", tmp.display()))?;
    std::fs::rename(&tmp, target).map_err(|e| format!("cannot rename {} to {}: {e}", tmp.display(), target.display()))
}
