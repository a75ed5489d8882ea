//! Runs whose blocked step keeps its force records in cache only (every
//! step but the last) against the same scenes in separate stages: the
//! same bits in every history and in the final world, forces included.
//! The scaled scenes are blocked by force (`Blocking::Always`, a global
//! setting, so this file holds one test). The bar's right-end dashpots
//! read the kept disks' forces every step, which the pipeline sums while
//! the records are in the ring; Lamb's point load and boundary springs
//! add to their disks' forces past the step (`LoadRedo`), which the step
//! then sums for those disks alone; the final world's forces come from the
//! last step's records, which that step writes in full, but for the loaded
//! disks', which are kept as the loads left them.

mod common;
use common::*;

use demwave::physics::blocked::Blocking;

fn same_bits_blocked_as_apart(scene: &std::path::Path, sets: &[&str]) {
    let dir = tmp_dir(&format!("record-ring-{}", scene.file_stem().unwrap().to_string_lossy()));
    let text = std::fs::read_to_string(scene).unwrap();
    std::fs::write(dir.join("noop.rhai"), "fn nothing(sim) {}\n").unwrap();
    let fused = write_scene(&dir, "fused.dem", &text);
    let apart =
        write_scene(&dir, "apart.dem", &format!("{text}\ncallback noop {{ script = \"noop.rhai\"  function = nothing  at = step }}\n"));
    let plan = demwave::compile(&demwave::load_scene(&fused, sets).unwrap()).unwrap().plan.describe();
    assert!(plan.contains("records kept there only"), "{plan}");
    let (a, b) = (run_scene(&fused, sets), run_scene(&apart, sets));
    assert!(a.recorder.t.len() > 100);
    for name in &a.recorder.names {
        let (u, v) = (col(&a.recorder, name), col(&b.recorder, name));
        assert!(u.iter().zip(v).all(|(x, y)| x.to_bits() == y.to_bits()), "{name} differs");
    }
    let (da, db) = (&a.world.disks, &b.world.disks);
    for (name, u, v) in [("x", &da.x, &db.x), ("vx", &da.vx, &db.vx), ("fx", &da.fx, &db.fx), ("torque", &da.torque, &db.torque)] {
        let k = (0..u.len()).find(|&k| u[k].to_bits() != v[k].to_bits());
        assert!(k.is_none(), "final {name}[{k:?}] differs");
    }
    // The wave reached the boundaries: forces act there.
    assert!(da.fx.iter().any(|&f| f != 0.0));
}

#[test]
fn runs_with_their_records_in_cache_match_separate_stages_to_the_bit() {
    Blocking::Always.set();
    same_bits_blocked_as_apart(&bar(), &["length=100", "height=20", "T=0.1", "duration=0.2"]);
    let lamb = root().join("scripts/paper/lamb.dem");
    same_bits_blocked_as_apart(&lamb, &["size=25", "T=0.1", "monitor_x=5", "duration=0.3"]);
}
