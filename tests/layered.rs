//! Layered ground: materials by region inside one pack, the bonds across
//! their interfaces, and packs bonded to each other where they touch.

mod common;

use common::{tmp_dir, write_scene};
use demwave::physics::contact_law::bond_params;

const TWO_MATERIALS: &str = "\
material rock { density = 2400 kg/m3  E_c = 8e8 Pa  kappa = 1  friction = 0  bond { E_b = 8e8 Pa  kappa = 1  radius_mult = 1 } }
material soil { density = 1800 kg/m3  E_c = 7e7 Pa  kappa = 1  friction = 0  bond { E_b = 7e7 Pa  kappa = 1  radius_mult = 1 } }
";

fn scene(text: &str, tag: &str) -> demwave::scene::Scene {
    let dir = tmp_dir(tag);
    let p = write_scene(&dir, "s.dem", text);
    demwave::load_scene(&p, &[]).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn a_region_gives_its_material_to_the_disks_inside_and_bonds_across_with_the_weaker_bond() {
    for (pattern, interface, weaker) in [("A", "", true), ("B", "", true), ("A", "interface = stronger", false)] {
        let text = format!(
            "{TWO_MATERIALS}pack g {{ material = rock  pattern = {pattern}  box = (0, 0, 10 m, 10 m)  radius = 0.25 m  r_min = 0.2 m  lambda = 1.5  seed = 1  {interface} }}\n\
             region soil_layer {{ material = soil  above = ((0, 6 m), (10 m, 6 m)) }}\n\
             run {{ duration = 0.01 s }}\n"
        );
        let s = scene(&text, &format!("region-{pattern}-{weaker}"));
        let built = demwave::assembly::build(&s).unwrap();
        let d = &built.world.disks;
        let (rock, soil) = (0u16, 1u16);
        for k in 0..d.len() {
            assert_eq!(d.material[k], if d.y[k] > 6.0 { soil } else { rock }, "disk {k} at y = {}", d.y[k]);
        }
        // Masses from each material's own density (the same disk sizes).
        let ratio = |m: u16| {
            let k = (0..d.len()).find(|&k| d.material[k] == m).unwrap();
            d.mass[k] / (std::f64::consts::PI * d.r[k] * d.r[k])
        };
        assert!((ratio(soil) / ratio(rock) - 1800.0 / 2400.0).abs() < 1e-12);
        // Every near pair is bonded, across the interface too: as many
        // bonds as the same pack of one material.
        let single = scene(
            &text.replace("region soil_layer", "region unused").replace("above = ((0, 6 m), (10 m, 6 m))", "box = (100, 100, 101, 101)"),
            "single",
        );
        let built_single = demwave::assembly::build(&single).unwrap();
        assert_eq!(built.world.bonds.len(), built_single.world.bonds.len(), "pattern {pattern}");
        // The interface bonds are the weaker (soil's) unless declared stronger.
        let c = &built.world.contacts;
        let mut across = 0;
        for b in 0..built.world.bonds.len() {
            let (i, j) = (c.i[b] as usize, c.j[b] as usize);
            if d.material[i] == d.material[j] {
                continue;
            }
            across += 1;
            let spec = &s.materials[if weaker { 1 } else { 0 }].bond.as_ref().unwrap();
            let want = bond_params(d.r[i], d.r[j], spec);
            let got = built.world.bonds.stiffness.at(b);
            assert!((got[3] - want[0]).abs() <= 1e-12 * want[0], "bond {b}: kbn A {} against {}", got[3], want[0]);
        }
        eprintln!("Pattern {pattern} ({}): {across} bonds across the interface", if weaker { "weaker" } else { "stronger" });
        assert!(across >= 15, "{across} interface bonds");
    }
}

#[test]
fn packs_declared_bonded_bond_where_they_touch() {
    let two = |bonded: &str| {
        format!(
            "{TWO_MATERIALS}pack low {{ material = rock  pattern = A  box = (0, 0, 10 m, 5 m)  radius = 0.25 m }}\n\
             pack high {{ material = soil  pattern = A  box = (0, 5 m, 10 m, 10 m)  radius = 0.25 m  {bonded} }}\n\
             run {{ duration = 0.01 s }}\n"
        )
    };
    let apart = demwave::assembly::build(&scene(&two(""), "packs-apart")).unwrap();
    let bonded = demwave::assembly::build(&scene(&two("bonded_to = low"), "packs-bonded")).unwrap();
    // The two lattices meet along y = 5 m: one bond per column, 20 columns.
    assert_eq!(bonded.world.bonds.len(), apart.world.bonds.len() + 20);
}

#[test]
fn bad_regions_and_pack_bonds_are_located_errors() {
    let cases = [
        ("region r { material = clay  box = (0, 0, 1, 1) }", "unknown material `clay`"),
        ("region r { material = soil }", "region `r` needs its shape"),
        ("region r { material = soil  box = (0, 0, 1, 1)  below = ((0, 1), (1, 1)) }", "region `r` has two shapes"),
        ("region r { material = soil  below = ((0, 1), (0, 2)) }", "the polyline's x must increase"),
        ("region r { material = loose  box = (0, 0, 1, 1) }", "material `loose` has no bond block, but its pack is bonded"),
        ("region r { material = soil  box = (0, 0, 1, 1)  pack = other }", "unknown pack `other`"),
    ];
    for (k, (region, want)) in cases.iter().enumerate() {
        let text = format!(
            "{TWO_MATERIALS}material loose {{ density = 1800 kg/m3  E_c = 7e7 Pa }}\npack g {{ material = rock  pattern = A  box = (0, 0, 10 m, 10 m)  radius = 0.25 m }}\n{region}\nrun {{ duration = 0.01 s }}\n"
        );
        let dir = tmp_dir(&format!("bad-region-{k}"));
        let p = write_scene(&dir, "s.dem", &text);
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_demwave")).arg("check").arg(&p).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "case {k}: {err}");
        assert!(err.contains(want), "case {k}: expected `{want}` in {err}");
        assert!(err.contains("s.dem:5:"), "case {k} points at the region: {err}");
    }
}
