//! `demwave plan --ranks N`: how the model splits over ranks, without MPI.

mod common;

use std::process::Command;

#[test]
fn plan_says_how_the_bar_splits_over_three_ranks() {
    let o = Command::new(env!("CARGO_BIN_EXE_demwave"))
        .current_dir(common::root())
        .args(["plan", "scripts/paper/bar_lf_rv.dem", "--ranks", "3"])
        .args(["--set", "length=300", "--set", "height=5"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("on 3 ranks: 3 slabs across x"), "{text}");
    let mut owned = 0;
    let mut ghosts = Vec::new();
    for line in text.lines().filter(|l| l.trim_start().starts_with("rank ")) {
        let words: Vec<&str> = line.split_whitespace().collect();
        owned += words[2].parse::<usize>().unwrap();
        ghosts.push(words[4].parse::<usize>().unwrap());
    }
    // 300 m x 5 m of 0.5 m disks: 6 000 disks, each owned once; the middle
    // slab holds two seams' ghosts (two columns of 10 each), the ends one.
    assert_eq!(owned, 6000, "{text}");
    assert_eq!(ghosts, vec![10, 20, 10], "{text}");
}
