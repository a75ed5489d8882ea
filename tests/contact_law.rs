//! How the unbonded contacts hold their law's parameters. When every
//! material has kappa 1 and one friction (the paper's scenes), only kn is
//! held per contact; otherwise kn, ks and friction are. Both must give the
//! same bits: a scene is run both ways (an unused second material with
//! another friction forces the per-contact form) through contact sliding,
//! separation and several grid rebuilds. Bonds, likewise, hold their
//! stiffness set and overlap at bonding once when every bond has the same
//! (a lattice), else per bond, to the same bits.

mod common;
use common::*;

use demwave::compile;
use demwave::model::contacts::{BondValues, UnbondedLaw};
use demwave::plan::compile::Compiled;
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
    let mut ctx = Context::new(None);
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

/// A bonded lattice driven at one side: equal disks of one material, so
/// every bond has the same stiffness set and overlap at bonding (0).
const LATTICE: &str = "material rock { density = 2500 kg/m3  E_c = 1.25e9 Pa  bond { E_b = 1.25e9 Pa } }\n\
    pack block { pattern = A  box = (0, 0, 20, 10)  radius = 0.25 }\n\
    wave kick = raised_cosine(0.5, 0.02)\n\
    drive left { x = kick }\n\
    run { duration = 0.05 s }\n";

#[test]
fn a_lattice_holds_its_bond_values_once_to_the_same_bits_as_per_bond() {
    let mut once = compiled_text("bonds-once", LATTICE);
    let b = &once.world.bonds;
    assert!(matches!(b.ref_overlap, BondValues::Uniform(o) if o.to_bits() == 0), "{:?}", b.ref_overlap.at(0));
    assert!(matches!(b.stiffness, BondValues::Uniform(_)));
    // A pre-stretch, so that the overlap at bonding counts: a kernel that
    // read another value than the one held would move the disks otherwise.
    let stretch = 1e-5;
    once.world.bonds.ref_overlap = BondValues::Uniform(stretch);
    let mut per_bond = compiled_text("bonds-per", LATTICE);
    let b = &mut per_bond.world.bonds;
    let n = b.len();
    b.ref_overlap = BondValues::PerBond(vec![stretch; n]);
    b.stiffness = BondValues::PerBond((0..n).map(|k| b.stiffness.at(k)).collect());
    let mut unstretched = compiled_text("bonds-plain", LATTICE);
    run(&mut once);
    run(&mut per_bond);
    run(&mut unstretched);
    let (a, b) = (&once.world, &per_bond.world);
    assert!(unstretched.world.disks.x.iter().zip(&a.disks.x).any(|(u, v)| u != v), "the overlap at bonding changes nothing");
    for (name, u, v) in [("x", &a.disks.x, &b.disks.x), ("vx", &a.disks.vx, &b.disks.vx), ("spin", &a.disks.spin, &b.disks.spin)] {
        if let Some(k) = (0..u.len()).find(|&k| u[k].to_bits() != v[k].to_bits()) {
            panic!("{name}[{k}]: {} (held once) vs {} (per bond)", u[k], v[k]);
        }
    }
    assert!(a.bonds.state.iter().zip(&b.bonds.state).all(|(s, t)| s[0].to_bits() == t[0].to_bits() && s[1].to_bits() == t[1].to_bits()));
    assert!(a.disks.vx.iter().any(|v| v.abs() > 1e-3), "the drive moved nothing");
}
