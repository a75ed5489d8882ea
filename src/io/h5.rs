//! The HDF5 result file, behind one small interface so the backend
//! (`hdf5-pure`, pure Rust) can be swapped.
//!
//! Layout: `/histories/t` and one 1-D dataset per monitor quantity
//! (chunked, unlimited, appended as the run goes); `/particles/{x,y,r,vx,vy,id}`
//! at the end; `/params` with one attribute a param (and its unit); root
//! attributes, typed, with the scene text, dt, steps, t_end and the
//! demwave version. The file is written under a `.partial` name and
//! renamed only when complete (by the caller, together with the run's
//! other outputs). While partial it stays self-consistent: each batch of
//! rows goes into every history dataset in one atomic commit, so a kill at
//! any moment leaves datasets of one length; the root attribute
//! `complete` is 0 until the last write, which sets it to 1.

use std::path::{Path, PathBuf};

use hdf5_pure::{AttrValue, File, FileBuilder, FileSpaceStrategy, MaxExtent};

/// A root attribute's value, typed as its readers expect it (h5py gives a
/// number for a number: `f.attrs["dt"] * 2` is a product).
#[derive(Clone, Debug, PartialEq)]
pub enum Attr {
    Text(String),
    Number(f64),
    Integer(i64),
}

impl Attr {
    fn value(&self) -> AttrValue {
        match self {
            Attr::Text(s) => AttrValue::String(s.clone()),
            Attr::Number(v) => AttrValue::F64(*v),
            Attr::Integer(i) => AttrValue::I64(*i),
        }
    }
}

/// A param as the file keeps it: in the group `/params`, one attribute a
/// param (a number in SI, or its text), and `NAME.unit` beside a number
/// (its SI unit; empty for a pure number).
#[derive(Clone, Debug)]
pub struct ParamAttr {
    pub name: String,
    pub value: Attr,
    pub unit: String,
}

pub struct ResultFile {
    partial: PathBuf,
    target: PathBuf,
    /// `None` only between closing and opening again (`new_session`).
    file: Option<File>,
    columns: Vec<String>,
}

pub struct FinalParticles<'a> {
    pub x: &'a [f64],
    pub y: &'a [f64],
    pub r: &'a [f64],
    pub vx: &'a [f64],
    pub vy: &'a [f64],
}

fn err(e: hdf5_pure::Error) -> String {
    format!("HDF5: {e}")
}

/// An HDF5 error while writing `path`, naming it.
fn write_failed(path: &Path, e: hdf5_pure::Error) -> String {
    format!("cannot write {}: {}", path.display(), err(e))
}

/// `bytes` as a new file at `path` (never through a link planted there).
fn write_fresh(path: &Path, bytes: &[u8]) -> Result<(), String> {
    super::commit::write_fresh(path, bytes).map(drop).map_err(|e| format!("cannot write {}: {e}", path.display()))
}

const CHUNK: u64 = 1024;

/// The file closed after a commit and not opened again (that open failed).
fn not_open(partial: &Path) -> String {
    format!("{} is not open (an earlier write failed)", partial.display())
}

impl ResultFile {
    /// `columns` are the history names after `t`.
    pub fn create(target: &Path, columns: &[String], attrs: &[(String, Attr)], params: &[ParamAttr]) -> Result<Self, String> {
        let partial = super::commit::partial_name(target);
        let mut b = FileBuilder::new();
        // Freed space is kept in the file, not in the writing session: a
        // session opened again on the file (a resumed run) then places what
        // it adds where the first would have, to the byte.
        b.with_file_space_strategy(FileSpaceStrategy::FsmAggr, true, 1);
        {
            let mut g = b.create_group("histories");
            for name in std::iter::once("t").chain(columns.iter().map(|s| s.as_str())) {
                g.create_dataset(name).with_f64_data(&[]).with_shape(&[0]).with_maxshape(&[MaxExtent::Unlimited]).with_chunks(&[CHUNK]);
            }
            b.add_group(g.finish());
        }
        {
            let mut g = b.create_group("params");
            for p in params {
                g.set_attr(&p.name, p.value.value());
                if matches!(p.value, Attr::Number(_)) {
                    g.set_attr(&format!("{}.unit", p.name), AttrValue::String(p.unit.clone()));
                }
            }
            b.add_group(g.finish());
        }
        for (k, v) in attrs {
            b.set_attr(k, v.value());
        }
        b.set_attr("complete", AttrValue::I64(0));
        let bytes = b.finish().map_err(|e| write_failed(&partial, e))?;
        write_fresh(&partial, &bytes)?;
        let file = File::open_rw(&partial).map_err(|e| write_failed(&partial, e))?;
        Ok(ResultFile { partial, target: target.to_path_buf(), file: Some(file), columns: columns.to_vec() })
    }

    /// The partial file as a checkpoint saved it, written back and opened
    /// to go on appending.
    pub fn reopen(target: &Path, columns: &[String], bytes: &[u8]) -> Result<Self, String> {
        let partial = super::commit::partial_name(target);
        write_fresh(&partial, bytes)?;
        let file = File::open_rw(&partial).map_err(|e| write_failed(&partial, e))?;
        Ok(ResultFile { partial, target: target.to_path_buf(), file: Some(file), columns: columns.to_vec() })
    }

    fn open(&self) -> Result<&File, String> {
        self.file.as_ref().ok_or_else(|| not_open(&self.partial))
    }

    pub fn partial(&self) -> &Path {
        &self.partial
    }

    /// Appends rows: `t` and one slice per column, equal lengths, all in
    /// one commit (a kill leaves either none or all of them in the file).
    pub fn append(&mut self, t: &[f64], cols: &[&[f64]]) -> Result<(), String> {
        if t.is_empty() {
            return Ok(());
        }
        let err = |e| write_failed(&self.partial, e);
        for (name, data) in std::iter::once(("t", t)).chain(self.columns.iter().map(|c| c.as_str()).zip(cols.iter().copied())) {
            self.open()?
                .dataset(&format!("histories/{name}"))
                .map_err(err)?
                .append_staged(|b| {
                    b.append(data);
                })
                .map_err(err)?;
        }
        self.open()?.commit().map_err(err)?;
        self.new_session()
    }

    /// Closes the file after a commit and opens it again: every commit is
    /// then the only one of its session. The writer keeps state of its own
    /// between commits (where freed space went), so a file opened again
    /// (a resumed run's) would place the next commit otherwise than a
    /// session that went on; with a session a commit, the bytes are the
    /// same however the run was stopped and resumed (tests/checkpoint.rs).
    /// Opening reads the file's metadata only.
    fn new_session(&mut self) -> Result<(), String> {
        let err = |e| write_failed(&self.partial, e);
        if let Some(file) = self.file.take() {
            file.close().map_err(err)?;
        }
        self.file = Some(File::open_rw(&self.partial).map_err(err)?);
        Ok(())
    }

    /// Adds snapshot `k` (time `t`): `/snapshots/NNNN/{x,y,r,FIELD...}`,
    /// attribute `t`, in one commit.
    pub fn snapshot(&mut self, k: usize, t: f64, arrays: &[(&str, &[f64])]) -> Result<(), String> {
        let err = |e| write_failed(&self.partial, e);
        if k == 0 {
            self.open()?.root().create_group_with("snapshots", |_| {}).map_err(err)?;
        }
        let group = format!("snapshots/{k:04}");
        self.open()?.root().create_group_with(&group, |_| {}).map_err(err)?;
        for (name, data) in arrays {
            self.open()?
                .root()
                .create_dataset(&format!("{group}/{name}"), |b| {
                    b.with_f64_data(data);
                })
                .map_err(err)?;
        }
        self.open()?.group(&group).map_err(err)?.set_attr("t", AttrValue::F64(t)).map_err(err)?;
        self.open()?.commit().map_err(err)?;
        self.new_session()
    }

    /// Writes the final particles and attributes and closes the file, still
    /// under its partial name: returns (partial, final) for the caller to
    /// rename once every output of the run is complete.
    pub fn finish(self, p: &FinalParticles, attrs: &[(String, Attr)], complete: bool) -> Result<(PathBuf, PathBuf), String> {
        let ResultFile { partial, target, file, .. } = self;
        let err = |e| write_failed(&partial, e);
        let file = file.ok_or_else(|| not_open(&partial))?;
        let ids: Vec<i64> = (0..p.x.len() as i64).collect();
        file.root().create_group_with("particles", |_| {}).map_err(err)?;
        for (name, data) in [("x", p.x), ("y", p.y), ("r", p.r), ("vx", p.vx), ("vy", p.vy)] {
            file.root()
                .create_dataset(&format!("particles/{name}"), |b| {
                    b.with_f64_data(data);
                })
                .map_err(err)?;
        }
        file.root()
            .create_dataset("particles/id", |b| {
                b.with_i64_data(&ids);
            })
            .map_err(err)?;
        for (k, v) in attrs {
            file.root().set_attr(k, v.value()).map_err(err)?;
        }
        file.root().set_attr("complete", AttrValue::I64(complete as i64)).map_err(err)?;
        file.close().map_err(err)?;
        Ok((partial, target))
    }
}

/// Reads one dataset back (tests, and `demwave` tools that post-process).
pub fn read_f64(path: &Path, dataset: &str) -> Result<Vec<f64>, String> {
    let f = File::open(path).map_err(err)?;
    f.dataset(dataset).map_err(err)?.read_f64().map_err(err)
}

/// A root attribute as text (a number in its shortest form).
pub fn read_attr(path: &Path, name: &str) -> Result<Option<String>, String> {
    read_group_attr(path, "", name).map(|a| a.map(|a| attr_text(&a)))
}

/// An attribute of the root (`group` empty) or of a group, typed.
pub fn read_group_attr(path: &Path, group: &str, name: &str) -> Result<Option<Attr>, String> {
    let f = File::open(path).map_err(err)?;
    let g = if group.is_empty() { f.root() } else { f.group(group).map_err(err)? };
    let attrs = g.attrs().map_err(err)?;
    Ok(attrs.get(name).map(|v| match v {
        AttrValue::String(s) | AttrValue::AsciiString(s) => Attr::Text(s.clone()),
        AttrValue::I64(i) => Attr::Integer(*i),
        AttrValue::F64(x) => Attr::Number(*x),
        other => Attr::Text(format!("{other:?}")),
    }))
}

fn attr_text(a: &Attr) -> String {
    match a {
        Attr::Text(s) => s.clone(),
        Attr::Number(v) => format!("{v}"),
        Attr::Integer(i) => i.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn histories_append_and_particles_read_back() {
        let dir = std::env::temp_dir().join(format!("demwave-h5-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let target = dir.join("result.h5");
        let cols = vec!["P1.vx".to_string()];
        let params = [
            ParamAttr { name: "cp".into(), value: Attr::Number(400.0), unit: "m/s".into() },
            ParamAttr { name: "kind".into(), value: Attr::Text("viscous".into()), unit: String::new() },
        ];
        let mut f = ResultFile::create(&target, &cols, &[("scene".into(), Attr::Text("text".into()))], &params).unwrap();
        f.append(&[0.0, 1.0], &[&[5.0, 6.0]]).unwrap();
        f.append(&[2.0], &[&[7.0]]).unwrap();
        assert!(!target.exists());
        let p = FinalParticles { x: &[1.0], y: &[2.0], r: &[0.5], vx: &[0.0], vy: &[0.0] };
        let (partial, done) = f.finish(&p, &[("steps".into(), Attr::Integer(3)), ("dt".into(), Attr::Number(2.5e-4))], true).unwrap();
        assert!(!target.exists());
        std::fs::rename(partial, done).unwrap();
        assert_eq!(read_f64(&target, "histories/P1.vx").unwrap(), vec![5.0, 6.0, 7.0]);
        assert_eq!(read_f64(&target, "histories/t").unwrap(), vec![0.0, 1.0, 2.0]);
        assert_eq!(read_f64(&target, "particles/r").unwrap(), vec![0.5]);
        assert_eq!(read_attr(&target, "scene").unwrap().as_deref(), Some("text"));
        assert_eq!(read_group_attr(&target, "", "steps").unwrap(), Some(Attr::Integer(3)));
        assert_eq!(read_group_attr(&target, "", "dt").unwrap(), Some(Attr::Number(2.5e-4)));
        assert_eq!(read_group_attr(&target, "params", "cp").unwrap(), Some(Attr::Number(400.0)));
        assert_eq!(read_group_attr(&target, "params", "cp.unit").unwrap(), Some(Attr::Text("m/s".into())));
        assert_eq!(read_group_attr(&target, "params", "kind").unwrap(), Some(Attr::Text("viscous".into())));
        assert_eq!(read_attr(&target, "steps").unwrap().as_deref(), Some("3"));
        std::fs::remove_dir_all(&dir).ok();
    }
}
