//! Checkpoints: a run's whole state between two steps, in one file of its
//! folder (`checkpoint.bin`), from which `demwave resume DIR` goes on.
//!
//! The file holds the scene (its text, path and `--set` values, and the
//! folder it was run from), a fingerprint of the model as built, and the
//! state: the world (disks, contacts with their shear history, bonds),
//! every stage's own (boundary springs' start positions, the free-field
//! column's model, the layer's start state, the static reactions, the
//! callbacks' store and dashpots), and the recorder's (rows, peaks, the
//! snapshots taken, the HDF5 file as committed). Resuming builds the scene
//! again and reads the state into it, so what only the build sets is not
//! stored. The resumed run's outputs are those of a run never stopped, to
//! the byte (tests/checkpoint.rs).
//!
//! Layout: a magic line, the format number, the state's bytes, and an
//! FNV-1a checksum of all before it. It is written under a partial name,
//! synced and renamed, so a kill leaves the last whole checkpoint.

use std::path::{Path, PathBuf};

use super::compile::Compiled;
use crate::io::record::Recorder;
use crate::model::state::{fnv1a, StateReader, StateWriter};
use crate::scene::Scene;

pub const FILE: &str = "checkpoint.bin";
const MAGIC: &[u8] = b"demwave checkpoint\n";
/// 2: an absorbing layer without a shift keeps six values per bond, not nine.
const FORMAT: u32 = 3;

/// What a run knows of itself that its checkpoints keep.
#[derive(Clone, Debug, Default)]
pub struct RunStart {
    /// The model's fingerprint as built (before the static stage).
    pub fingerprint: u64,
    pub static_steps: u64,
    pub static_ratio: f64,
    /// `--checkpoint-every` in seconds of wall time (0: none), kept for the
    /// resumed run.
    pub wall_every: f64,
}

/// A checkpoint read back: the scene to build and the state to read into it.
pub struct Checkpoint {
    pub scene_path: String,
    pub scene_text: String,
    pub overrides: Vec<(String, String)>,
    /// The folder the run was started from (the scene's relative paths
    /// are relative to it).
    pub cwd: PathBuf,
    /// The run's `--max-disks` and `--max-output`.
    pub limits: crate::scene::Limits,
    pub start: RunStart,
    /// Whether the plan had its static reactions stage (put in by the
    /// static stage, which a resumed run does not run again).
    pub static_reactions: bool,
    bytes: Vec<u8>,
    state_at: usize,
}

/// The model as built and its set-up (the boundaries' speeds and
/// coefficients the plan lists): what a checkpoint must be resumed into.
/// Taken before the static stage.
pub fn fingerprint(c: &Compiled) -> u64 {
    let mut bytes = c.world.build_fingerprint().to_le_bytes().to_vec();
    for f in &c.plan.folded {
        bytes.extend_from_slice(f.as_bytes());
    }
    fnv1a(&bytes)
}

/// Writes `dir/checkpoint.bin` of the run as it is between two steps.
pub fn write(dir: &Path, scene: &Scene, c: &Compiled, recorder: &mut Recorder, begun: &RunStart) -> Result<PathBuf, String> {
    // The magic and the format first, then the state, then the checksum,
    // in one buffer (a checkpoint is the size of the model: no copies).
    let mut w = StateWriter::new();
    w.bytes.extend_from_slice(MAGIC);
    w.bytes.extend_from_slice(&FORMAT.to_le_bytes());
    w.section("header");
    w.text(env!("CARGO_PKG_VERSION"));
    w.text(&scene.path);
    w.text(&scene.text);
    w.value(scene.overrides.len() as u64);
    for (k, v) in &scene.overrides {
        w.text(k);
        w.text(v);
    }
    let cwd = std::env::current_dir().map_err(|e| format!("cannot tell the current folder: {e}"))?;
    w.text(&cwd.to_string_lossy());
    w.value(scene.limits.max_disks);
    w.value(scene.limits.max_output_bytes);
    w.value(begun.fingerprint);
    w.value(begun.static_steps);
    w.value(begun.static_ratio);
    w.value(begun.wall_every);
    w.value(c.plan.stages.iter().any(|s| super::is::<crate::boundary::static_switch::StaticReactions>(s.as_ref())));
    c.world.save_state(&mut w);
    c.plan.save_state(&mut w);
    recorder.save_state(&mut w)?;
    if let Some(why) = w.refused {
        return Err(format!("no checkpoint can be written: {why}"));
    }
    let mut bytes = w.bytes;
    let sum = fnv1a(&bytes);
    bytes.extend_from_slice(&sum.to_le_bytes());
    let path = dir.join(FILE);
    crate::io::commit::write_atomic_bytes(&path, &bytes)?;
    Ok(path)
}

/// Largest checkpoint read: far above the state of the largest model
/// (`--max-disks`) one machine holds.
const MAX_BYTES: u64 = 64 << 30;

/// Reads `dir/checkpoint.bin`: its header, checked whole (magic, format,
/// checksum, this program's version).
pub fn read(dir: &Path) -> Result<Checkpoint, String> {
    let path = dir.join(FILE);
    let shown = path.display();
    if !path.exists() {
        return Err(format!(
            "{shown}: no checkpoint here (a run writes one with `checkpoint {{ every = T }}` in its scene or `run --checkpoint-every`)"
        ));
    }
    let bytes = crate::io::files::ReadAccess::anywhere().read(&path, MAX_BYTES).map_err(|e| format!("cannot read {shown}: {e}"))?;
    if !bytes.starts_with(MAGIC) {
        return Err(format!("{shown} is not a demwave checkpoint"));
    }
    if bytes.len() < MAGIC.len() + 12 {
        return Err(format!("{shown} is cut short"));
    }
    let (body, sum) = bytes.split_at(bytes.len() - 8);
    if fnv1a(body).to_le_bytes() != sum {
        return Err(format!("{shown} is damaged (its checksum does not match)"));
    }
    let format = u32::from_le_bytes(body[MAGIC.len()..MAGIC.len() + 4].try_into().expect("4 bytes"));
    if format != FORMAT {
        return Err(format!("{shown} is of checkpoint format {format}; this demwave reads format {FORMAT}"));
    }
    let start = MAGIC.len() + 4;
    let mut r = StateReader::new(&body[start..]);
    let header = (|| -> Result<_, String> {
        r.section("header")?;
        let version = r.text()?;
        let scene_path = r.text()?;
        let scene_text = r.text()?;
        let n = r.value::<u64>()?;
        let overrides = (0..n).map(|_| Ok((r.text()?, r.text()?))).collect::<Result<Vec<_>, String>>()?;
        let cwd = PathBuf::from(r.text()?);
        let max_disks = r.value()?;
        let max_output_bytes = r.value()?;
        let run_start = RunStart { fingerprint: r.value()?, static_steps: r.value()?, static_ratio: r.value()?, wall_every: r.value()? };
        let static_reactions = r.value()?;
        Ok((
            version,
            scene_path,
            scene_text,
            overrides,
            cwd,
            crate::scene::Limits { max_disks, max_output_bytes },
            run_start,
            static_reactions,
        ))
    })()
    .map_err(|e| format!("{shown}: {e}"))?;
    let (version, scene_path, scene_text, overrides, cwd, limits, run_start, static_reactions) = header;
    if version != env!("CARGO_PKG_VERSION") {
        return Err(format!(
            "{shown} was written by demwave {version}; this is demwave {}: run the scene again, or resume with the version that wrote it",
            env!("CARGO_PKG_VERSION")
        ));
    }
    let state_at = body.len() - r.remaining();
    let mut bytes = bytes;
    bytes.truncate(bytes.len() - 8); // the checksum off
    Ok(Checkpoint { scene_path, scene_text, overrides, cwd, limits, start: run_start, static_reactions, bytes, state_at })
}

impl Checkpoint {
    /// The scene file as the run read it, where the scene's relative
    /// paths (records, scripts) are to be found.
    pub fn scene_location(&self) -> PathBuf {
        self.cwd.join(&self.scene_path)
    }

    /// Reads the state into `c` (the same scene built again) and `recorder`
    /// (its new one), and puts the partial files in `dir` back as they were.
    pub fn restore(&self, c: &mut Compiled, recorder: &mut Recorder, dir: Option<&Path>) -> Result<(), String> {
        if fingerprint(c) != self.start.fingerprint {
            return Err(
                "the scene builds another model than the one the checkpoint was taken of (a file it reads has changed, or this demwave builds it otherwise)".into(),
            );
        }
        if self.static_reactions {
            let Some(st) = &c.statics else {
                return Err("the checkpoint has static reactions, the scene no static stage".into());
            };
            super::statics::insert_reactions(&mut c.plan, c.reaction_slot, st.held.clone());
        }
        let mut r = StateReader::new(&self.bytes[self.state_at..]);
        c.world.restore_state(&mut r)?;
        if c.world.step > c.steps || !c.world.t.is_finite() {
            return Err(format!("step {} (t = {}) is not a step of this run's {}", c.world.step, c.world.t, c.steps));
        }
        if c.world.dt.to_bits() != c.dt.to_bits() {
            return Err(format!("the checkpoint's time step {:e} s is not the scene's {:e} s", c.world.dt, c.dt));
        }
        c.plan.restore_state(&mut r)?;
        recorder.restore_state(&mut r, dir)?;
        if !r.is_done() {
            return Err("the checkpoint has more state than the scene's model takes".into());
        }
        Ok(())
    }
}
