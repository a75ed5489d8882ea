//! `demwave measure` and `cp = measured`: a pack's bulk density and its P
//! and S wave speeds measured on the pack itself. A strip of the pack (its
//! own pbrick tiling, periodic across, 80 mean diameters long) is driven at
//! one end with a raised-cosine velocity pulse 20 mean diameters long,
//! along the strip (P) or across it (S); the speed is the distance between
//! two slabs of disks over the delay that best aligns their mean
//! velocities (the cross-correlation's peak). Eq. 11 estimates both from
//! the moduli; on a random pack the P speed is lower (865 m/s against
//! 1000 for the lambda 2 bar), and on the lattice the shear speed is.
//! The speeds are the elastic ones (the strip leaves damping out); a
//! damped pack or layer has its damping ratio measured besides
//! (`damping`), on a strip that keeps it.

mod cache;
mod damping;
pub mod reflection;
mod strip;

pub use cache::key as cache_key;
pub use damping::MeasuredDamping;
pub use strip::Polarisation;

use crate::diag::{num, Diag};
use crate::scene::Scene;

/// What `demwave measure` reports of one pack.
#[derive(Clone, Debug, PartialEq)]
pub struct PackSpeeds {
    pub name: String,
    /// Bulk density (mass over the packed area), kg/m3.
    pub rho: f64,
    pub cp: f64,
    pub cs: f64,
    /// Eq. 11's estimates, for comparison.
    pub cp_eq11: f64,
    pub cs_eq11: f64,
    /// Disks in the strip the speeds were measured on.
    pub strip_disks: usize,
}

/// Measures (or reads from the cache) the speeds of pack `pack`.
pub fn pack_speeds(scene: &Scene, pack: usize) -> Result<PackSpeeds, String> {
    let key = cache::key(scene, pack);
    if let Some(found) = cache::read(&key, &scene.packs[pack].name) {
        return Ok(found);
    }
    let p = strip::run(scene, pack, Polarisation::P)?;
    let s = strip::run(scene, pack, Polarisation::S)?;
    let (cp_eq11, cs_eq11) = scene.materials[scene.packs[pack].material].eq11_speeds(p.rho);
    let out =
        PackSpeeds { name: scene.packs[pack].name.clone(), rho: p.rho, cp: p.speed, cs: s.speed, cp_eq11, cs_eq11, strip_disks: p.disks };
    cache::write(&key, &out);
    Ok(out)
}

/// The materials pack `pack` holds: its own, then its regions' (in order,
/// each once).
pub fn materials_of_pack(scene: &Scene, pack: usize) -> Vec<usize> {
    let mut out = vec![scene.packs[pack].material];
    for r in scene.regions.iter().filter(|r| r.pack.is_none_or(|p| p == pack)) {
        if !out.contains(&r.material) {
            out.push(r.material);
        }
    }
    out
}

/// The speeds of pack `pack` made of `material` throughout (a layer of
/// it): named `pack/material` when that is not the pack's own.
pub fn layer_speeds(scene: &Scene, pack: usize, material: usize) -> Result<PackSpeeds, String> {
    if material == scene.packs[pack].material && scene.regions.is_empty() {
        return pack_speeds(scene, pack);
    }
    let mut s = scene.clone();
    s.packs[pack].material = material;
    s.regions.clear();
    let mut m = pack_speeds(&s, pack)?;
    if material != scene.packs[pack].material {
        m.name = format!("{}/{}", scene.packs[pack].name, scene.materials[material].name);
    }
    Ok(m)
}

/// The scene with every `measured` boundary speed replaced by the
/// measurement of the pack its side belongs to, and one line per such
/// boundary saying what was used (for `demwave plan`).
pub fn resolve(scene: &Scene) -> Result<(Scene, Vec<String>), Diag> {
    let mut out = scene.clone();
    let mut notes = Vec::new();
    for b in out.boundaries.iter_mut() {
        if !b.kind.has_dashpots() {
            continue;
        }
        let pack = scene.pack_of_side(b.side);
        let m = if b.cp_measured || b.cs_measured {
            pack_speeds(scene, pack)
                .map_err(|e| Diag::at(b.span, format!("cannot measure the wave speeds of pack `{}`: {e}", scene.packs[pack].name)))?
        } else {
            estimates(scene, pack)
        };
        if b.cp_measured {
            b.cp = m.cp;
        }
        if b.cs_measured {
            b.cs = m.cs;
        }
        // A layered pack: each material's own impedance on its disks.
        let materials = materials_of_pack(scene, pack);
        if b.per_material && materials.len() > 1 {
            for &mat in &materials {
                let l = if b.cp_measured || b.cs_measured {
                    layer_speeds(scene, pack, mat).map_err(|e| {
                        Diag::at(b.span, format!("cannot measure the wave speeds of material `{}`: {e}", scene.materials[mat].name))
                    })?
                } else {
                    let rho = scene.materials[mat].nominal_density();
                    let (cp, cs) = scene.materials[mat].eq11_speeds(rho);
                    PackSpeeds { name: scene.materials[mat].name.clone(), rho, cp, cs, cp_eq11: cp, cs_eq11: cs, strip_disks: 0 }
                };
                let (cp_eq11, cs_eq11) = scene.materials[mat].eq11_speeds(scene.materials[mat].nominal_density());
                let cp = if b.cp_measured { l.cp } else { cp_eq11 };
                let cs = if b.cs_measured { l.cs } else { cs_eq11 };
                let rho = if b.cp_measured || b.cs_measured { l.rho } else { scene.materials[mat].nominal_density() };
                b.by_material.push((mat, rho, cp, cs));
                notes.push(format!(
                    "boundary {}: on material `{}`: rho = {:.1} kg/m3, cp = {cp:.1} m/s ({}), cs = {cs:.1} m/s ({})",
                    b.side.name(),
                    scene.materials[mat].name,
                    rho,
                    if b.cp_measured { "measured" } else { "eq. 11" },
                    if b.cs_measured { "measured" } else { "eq. 11" },
                ));
            }
        }
        let says = |measured: bool| if measured { "measured" } else { "as written, or eq. 11" };
        notes.push(format!(
            "boundary {}: cp = {:.1} m/s ({}), cs = {:.1} m/s ({}), rho = {} kg/m3; pack `{}` (eq. 11: cp {:.1}, cs {:.1} m/s){}",
            b.side.name(),
            b.cp,
            says(b.cp_measured),
            b.cs,
            says(b.cs_measured),
            num(b.rho),
            m.name,
            m.cp_eq11,
            m.cs_eq11,
            if b.cp_measured { "; the dashpots share the side's length" } else { "" }
        ));
    }
    Ok((out, notes))
}

/// Eq. 11's estimates alone (nothing measured) for pack `pack`.
fn estimates(scene: &Scene, pack: usize) -> PackSpeeds {
    let p = &scene.packs[pack];
    let m = &scene.materials[p.material];
    let rho = m.nominal_density();
    let (cp, cs) = m.eq11_speeds(rho);
    PackSpeeds { name: p.name.clone(), rho, cp, cs, cp_eq11: cp, cs_eq11: cs, strip_disks: 0 }
}

/// One side of the built model, as its dashpots would see it.
#[derive(Clone, Debug)]
pub struct SideImpedance {
    pub side: &'static str,
    pub disks: usize,
    /// The side's disks' summed diameters over the side's length: what a
    /// dashpot per disk diameter overstates the impedance by.
    pub diameters_over_length: f64,
    /// `rho cp` and `rho cs` of the side's pack (kg/(m2 s): per unit
    /// length of side and unit thickness).
    pub rho_cp: f64,
    pub rho_cs: f64,
}

/// `demwave measure`: every pack's speeds and every side's impedance.
pub fn report(scene: &Scene) -> Result<(Vec<PackSpeeds>, Vec<SideImpedance>), Diag> {
    let mut packs = Vec::new();
    for k in 0..scene.packs.len() {
        let name = &scene.packs[k].name;
        // A layered pack: one line a layer (material), the pack's own first.
        for m in materials_of_pack(scene, k) {
            packs.push(layer_speeds(scene, k, m).map_err(|e| Diag::at(scene.packs[k].span, format!("cannot measure pack `{name}`: {e}")))?);
        }
    }
    let built = crate::assembly::build(scene)?;
    let mut sides = Vec::new();
    for side in crate::scene::Side::ALL {
        let Some(g) = scene.group_index(side.name()) else { continue };
        let disks = &built.groups[g];
        if disks.is_empty() || scene.packs[0].periodic[side.normal_axis()] {
            continue;
        }
        let share = crate::boundary::dashpots::length_share(side, disks, &built.world);
        let own = &scene.packs[scene.pack_of_side(side)].name;
        let p = packs.iter().find(|p| &p.name == own).expect("every pack is measured");
        sides.push(SideImpedance {
            side: side.name(),
            disks: disks.len(),
            diameters_over_length: 1.0 / share,
            rho_cp: p.rho * p.cp,
            rho_cs: p.rho * p.cs,
        });
    }
    Ok((packs, sides))
}

/// The damping ratio of every damped pack and layer of `scene`, measured
/// (`damping::layer_damping`), in `packs`' order (their elastic shear
/// speeds unwrap the phase).
pub fn damping_report(scene: &Scene, packs: &[PackSpeeds]) -> Result<Vec<MeasuredDamping>, Diag> {
    let mut out = Vec::new();
    let mut at = 0;
    for k in 0..scene.packs.len() {
        let name = &scene.packs[k].name;
        for m in materials_of_pack(scene, k) {
            let p = &packs[at];
            at += 1;
            let measured = damping::layer_damping(scene, k, m, &p.name, p.cs)
                .map_err(|e| Diag::at(scene.packs[k].span, format!("cannot measure the damping of pack `{name}`: {e}")))?;
            out.extend(measured);
        }
    }
    Ok(out)
}

/// The report as text (one line a pack, one a side, one a damped pack or
/// layer).
pub fn text(packs: &[PackSpeeds], sides: &[SideImpedance], damping: &[MeasuredDamping]) -> String {
    let mut s = String::new();
    for p in packs {
        s += &format!(
            "pack {}: rho {:.1} kg/m3, cp {:.1} m/s, cs {:.1} m/s (eq. 11: cp {:.1}, cs {:.1}; measured on a strip of {} disks)\n",
            p.name, p.rho, p.cp, p.cs, p.cp_eq11, p.cs_eq11, p.strip_disks
        );
    }
    for d in sides {
        s += &format!(
            "side {}: {} disks, summed diameters {:.4} x the side's length; rho cp {:.4e}, rho cs {:.4e} kg/(m2 s)\n",
            d.side, d.disks, d.diameters_over_length, d.rho_cp, d.rho_cs
        );
    }
    for d in damping {
        let at: Vec<String> = d.points.iter().map(|(f, xi, declared)| format!("{xi:.4} at {f:.2} Hz (declared {declared:.4})")).collect();
        s += &format!("pack {}: damping ratio {} (from a shear pulse's spectra at two slabs)\n", d.name, at.join(", "));
    }
    s
}

/// The report as one JSON object: `packs` (name, rho, cp, cs, cp_eq11,
/// cs_eq11, strip_disks), `sides` (side, disks, diameters_over_length,
/// rho_cp, rho_cs) and `damping` (name, and `points`: frequency,
/// measured, declared).
pub fn json(packs: &[PackSpeeds], sides: &[SideImpedance], damping: &[MeasuredDamping]) -> serde_json::Value {
    serde_json::json!({
        "packs": packs.iter().map(|p| serde_json::json!({
            "name": p.name, "rho": p.rho, "cp": p.cp, "cs": p.cs, "cp_eq11": p.cp_eq11, "cs_eq11": p.cs_eq11, "strip_disks": p.strip_disks,
        })).collect::<Vec<_>>(),
        "sides": sides.iter().map(|d| serde_json::json!({
            "side": d.side, "disks": d.disks, "diameters_over_length": d.diameters_over_length, "rho_cp": d.rho_cp, "rho_cs": d.rho_cs,
        })).collect::<Vec<_>>(),
        "damping": damping.iter().map(|d| serde_json::json!({
            "name": d.name,
            "points": d.points.iter().map(|(f, xi, declared)| serde_json::json!({"frequency": f, "measured": xi, "declared": declared})).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
    })
}
