//! How the unbonded contacts hold their law's parameters. When every
//! material has kappa 1 and one friction (the paper's scenes), only kn is
//! held per contact; otherwise kn, ks and friction are. Both must give the
//! same bits: a scene is run both ways (an unused second material with
//! another friction forces the per-contact form) through contact sliding,
//! separation and several grid rebuilds.

mod common;
use common::*;

use demwave::model::contacts::UnbondedLaw;
use demwave::plan::compile::{compile, Compiled};
use demwave::plan::Context;

/// A periodic random pack, loaded hard at its centre so that contacts
/// slide (friction caps the shear), open and form, and the grid rebuilds.
const PACK: &str = "material sand { density = 2000 kg/m3  E_c = 1e8 Pa  friction = 0.5 }\n\
    pack bed { pattern = B  material = sand  box = (0, 0, 12, 12)  r_min = 0.2  lambda = 1.5  seed = 3  brick = (6, 6)  periodic = x, y }\n\
    wave kick = raised_cosine(3e7, 0.05)\n\
    group src = nearest(6, 6)\n\
    load src { x = kick }\n\
    run { duration = 0.1 s }\n";

/// The pack, with `extra` lines after it, compiled.
fn compiled(tag: &str, extra: &str) -> Compiled {
    compiled_text(tag, &format!("{PACK}{extra}"))
}

fn compiled_text(tag: &str, text: &str) -> Compiled {
    let dir = tmp_dir(tag);
    let path = write_scene(&dir, "pack.dem", text);
    let scene = demwave::load_scene(&path, &[]).unwrap_or_else(|e| panic!("{e}"));
    compile(&scene).unwrap_or_else(|d| panic!("{}", d.render(&scene.path, &scene.text)))
}

fn run(c: &mut Compiled) {
    let mut ctx = Context { recorder: None };
    for _ in 0..c.steps {
        c.plan.step(&mut c.world, &mut ctx).unwrap_or_else(|e| panic!("run failed: {}", e.message));
    }
}

#[test]
fn shared_law_holds_kn_alone() {
    let c = compiled("law-shared", "");
    let ct = &c.world.contacts;
    assert_eq!(ct.law, UnbondedLaw::ShearIsNormal { friction: 0.5 });
    assert!(ct.len() > 1000, "{} contacts", ct.len());
    assert_eq!(ct.kn.len(), ct.len() - ct.bonded);
    assert_eq!((ct.ks.capacity(), ct.friction.capacity()), (0, 0), "ks and friction held per contact");
}

#[test]
fn per_contact_law_when_materials_differ() {
    let spare = "material spare { density = 2000 kg/m3  E_c = 1e8 Pa  friction = 0.3 }\n";
    let c = compiled("law-friction", spare);
    assert_eq!(c.world.contacts.law, UnbondedLaw::PerContact);
    let stiff = "material spare { density = 2000 kg/m3  E_c = 1e8 Pa  friction = 0.5  kappa = 2 }\n";
    let c = compiled("law-kappa", stiff);
    assert_eq!(c.world.contacts.law, UnbondedLaw::PerContact);
    // The pack's own pairs still have ks = kn and friction 0.5.
    let ct = &c.world.contacts;
    for k in ct.bonded..ct.len() {
        let (kn, ks, mu) = ct.unbonded_params(k);
        assert_eq!((ks.to_bits(), mu), (kn.to_bits(), 0.5), "contact {k}");
    }
}

#[test]
fn both_forms_give_the_same_bits() {
    let mut shared = compiled("law-a", "");
    let mut per_contact = compiled("law-b", "material spare { density = 2000 kg/m3  E_c = 1e8 Pa  friction = 0.3 }\n");
    assert_ne!(shared.world.contacts.law, per_contact.world.contacts.law);
    run(&mut shared);
    run(&mut per_contact);
    let rebuilds = shared.plan.counter("rebuilds");
    assert!(rebuilds >= 3, "only {rebuilds} grid rebuilds: the list's refill is not exercised");
    let (a, b) = (&shared.world, &per_contact.world);
    // Friction must matter here, or a wrong one would go unseen: the same
    // run with a lower friction ends elsewhere.
    let mut lower = compiled_text("law-c", &PACK.replace("friction = 0.5", "friction = 0.45"));
    run(&mut lower);
    assert!(lower.world.disks.x.iter().zip(&a.disks.x).any(|(u, v)| u != v), "friction changes nothing in this run");
    for (name, u, v) in [
        ("x", &a.disks.x, &b.disks.x),
        ("vx", &a.disks.vx, &b.disks.vx),
        ("spin", &a.disks.spin, &b.disks.spin),
        ("shear", &a.contacts.shear, &b.contacts.shear),
    ] {
        assert_eq!(u.len(), v.len(), "{name}");
        if let Some(k) = (0..u.len()).find(|&k| u[k].to_bits() != v[k].to_bits()) {
            panic!("{name}[{k}]: {} (kn alone) vs {} (per contact)", u[k], v[k]);
        }
    }
    assert!(a.disks.vx.iter().any(|v| v.abs() > 1e-3), "the load moved nothing");
}
