//! A rank's share of the model: which disks it owns and which it holds
//! as ghosts, its world made from the whole model's, and the ghost lists
//! it refreshes every step.
//!
//! The whole model (`store`) is made current on every rank at each
//! neighbour rebuild (every rank sends the disks it owns, the bonds and
//! the carried contact shear whose first disk it owns), the disks are
//! dealt to the slabs their centres are in, and each rank's world and
//! plan are made again. Between rebuilds only the ghosts move: each step
//! every rank sends its neighbours the positions, velocities and spins
//! of the disks they hold as ghosts.

use std::time::{Duration, Instant};

use super::split::Split;
use crate::comm::{from_f64, to_f64, Comm};
use crate::model::contacts::BondValues;
use crate::model::{Contacts, World};
use crate::stage::{visit, visit_mut, Keys, Localization, Plan};

/// Numbers sent for each disk that changes hands (its index and motion).
const MOTION: usize = 9;
/// Numbers sent for each ghost each step: x, y, vx, vy, spin.
const GHOST: usize = 5;
/// Numbers sent for each bond at a rebuild: its index, shear force,
/// moment, whether broken, reference overlap.
const BOND: usize = 5;

pub struct Share {
    pub comm: &'static dyn Comm,
    pub split: Split,
    /// Reach of a ghost beyond the slab: a pair is listed when closer than
    /// r_i + r_j + skin.
    margin: f64,
    half_skin: f64,
    /// The whole model: current at each rebuild, and at rank 0 for what
    /// the monitors read each step.
    pub store: World,
    /// Carried shear of the unbonded pairs at the last rebuild (global
    /// indices, by pair).
    shear: Vec<(u32, u32, f64)>,
    /// The plan built for the whole model, from which each rank's is made.
    template: Plan,
    pub world: World,
    pub plan: Plan,
    pub gid: Vec<u32>,
    pub owned: Vec<bool>,
    owned_local: Vec<u32>,
    bond_gid: Vec<u32>,
    /// The disks the monitors read (global, ascending); of them, those
    /// this rank owns (global, local), and how many each rank owns.
    watched: Vec<u32>,
    watched_owned: Vec<(u32, u32)>,
    watched_by: Vec<usize>,
    send: Vec<Vec<u32>>,
    recv: Vec<Vec<u32>>,
    /// Owned disks' positions at the last rebuild.
    reference: Vec<[f64; 2]>,
    pub rebuilds: u64,
    /// Disks this rank took over from another at its rebuilds (migrations).
    pub received: u64,
    pub bytes_sent: u64,
    pub wait: Duration,
}

impl Share {
    /// Deals the model `store` out (its plan `template`) and makes this
    /// rank's share. `skin`: the neighbour grid's (0 without one).
    pub fn new(comm: &'static dyn Comm, store: World, template: Plan, skin: f64, watched: Vec<u32>) -> Result<Share, String> {
        let split = Split::new(&store.disks, store.period.as_ref(), comm.size());
        let margin = ghost_margin(&store, skin);
        let mut s = Share {
            comm,
            split,
            margin,
            half_skin: 0.5 * skin,
            store,
            shear: Vec::new(),
            template,
            world: World::default(),
            plan: Plan::new(),
            gid: Vec::new(),
            owned: Vec::new(),
            owned_local: Vec::new(),
            bond_gid: Vec::new(),
            watched,
            watched_owned: Vec::new(),
            watched_by: Vec::new(),
            send: Vec::new(),
            recv: Vec::new(),
            reference: Vec::new(),
            rebuilds: 0,
            received: 0,
            bytes_sent: 0,
            wait: Duration::ZERO,
        };
        s.deal()?;
        Ok(s)
    }

    /// The whole model's unbonded pairs (beyond its bonds) are not kept:
    /// each rank lists its own.
    fn drop_store_pairs(&mut self) {
        let nb = self.store.bonds.len();
        let c = &mut self.store.contacts;
        c.clear_from(nb);
        for v in [&mut c.adj, &mut c.adj_start] {
            *v = Vec::new();
        }
        c.free_out = Vec::new();
    }

    /// Deals the store's disks to the slabs they are in, and makes this rank's share.
    fn deal(&mut self) -> Result<(), String> {
        if self.rebuilds == 0 {
            // The compiled list's carried shear (none yet, but as one process has it).
            let c = &self.store.contacts;
            self.shear = (c.bonded..c.len()).filter(|&k| c.shear[k] != 0.0).map(|k| (c.i[k], c.j[k], c.shear[k])).collect();
            self.drop_store_pairs();
        }
        self.rebuilds += 1;
        let me = self.comm.rank();
        let st = &self.store;
        let n = st.disks.len();
        let (at, owner) = self.split.deal(&st.disks);
        let (local, bonds) = holds(&self.split, st, self.margin, &at, &owner, me);
        let nb = st.bonds.len();
        let (bi, bj) = (&st.contacts.i[..nb], &st.contacts.j[..nb]);
        if self.rebuilds > 1 {
            let was: Vec<u32> = self.owned_local.iter().map(|&k| self.gid[k as usize]).collect();
            self.received += (0..n as u32).filter(|&g| owner[g as usize] == me && was.binary_search(&g).is_err()).count() as u64;
        }
        self.gid = (0..n as u32).filter(|&k| local[k as usize]).collect();
        self.owned = self.gid.iter().map(|&g| owner[g as usize] == me).collect();
        self.owned_local = (0..self.gid.len() as u32).filter(|&k| self.owned[k as usize]).collect();
        let local_of = |g: u32| self.gid.binary_search(&g).ok().map(|k| k as u32);

        let mut w = World {
            disks: st.disks.subset(&self.gid),
            contacts: Contacts::default(),
            bonds: st.bonds.subset(&bonds),
            period: st.period,
            t: st.t,
            dt: st.dt,
            step: st.step,
            travel: 0.0,
            books: None,
            cracks: Vec::new(),
        };
        let c = &mut w.contacts;
        c.generation = self.world.contacts.generation + 1;
        c.reserve_bonded(bonds.len());
        for &b in &bonds {
            c.push_bonded(local_of(bi[b as usize]).unwrap(), local_of(bj[b as usize]).unwrap());
        }
        // The carried shear of the pairs it holds both disks of: the
        // neighbour rebuild at the next step keeps it for the pairs that persist.
        carry_pairs(c, self.shear.iter().filter_map(|&(i, j, s)| Some((local_of(i)?, local_of(j)?, s))));
        c.rebuild_adjacency(self.gid.len());
        self.bond_gid = bonds;

        // Who holds which ghost: each rank asks the owners for theirs.
        let size = self.comm.size();
        let mut recv = vec![Vec::new(); size];
        for (k, &g) in self.gid.iter().enumerate() {
            if !self.owned[k] {
                recv[owner[g as usize]].push(k as u32);
            }
        }
        let asks: Vec<Vec<f64>> = recv.iter().map(|l| l.iter().map(|&k| self.gid[k as usize] as f64).collect()).collect();
        let asked = self.comm.exchange(&asks);
        self.send = asked.iter().map(|l| l.iter().map(|&g| local_of(g as u32).expect("an owned disk")).collect()).collect();
        self.recv = recv;
        self.watched_by = vec![0; size];
        for &g in &self.watched {
            self.watched_by[owner[g as usize]] += 1;
        }
        self.watched_owned = self.watched.iter().filter(|&&g| owner[g as usize] == me).map(|&g| (g, local_of(g).unwrap())).collect();
        self.reference = self.owned_local.iter().map(|&k| [w.disks.x[k as usize], w.disks.y[k as usize]]).collect();

        let mut loc = Localization::new(&w, &self.gid, &self.owned);
        loc.bonds = Some(&self.bond_gid);
        let mut plan = Plan::new();
        for s in &self.template.stages {
            plan.push_boxed(s.localized(&loc)?);
        }
        plan.folded = self.template.folded.clone();
        plan.forces_on_demand = self.template.forces_on_demand;
        plan.final_forces = loc.owned_of(&self.template.final_forces).0;
        if self.plan.timers.len() == plan.timers.len() {
            plan.timers = std::mem::take(&mut self.plan.timers);
        }
        drop(loc);
        self.plan = plan;
        self.world = w;
        Ok(())
    }

    /// Makes the store current: every rank sends every rank (or rank 0
    /// only, unless `everywhere`) the disks it owns, the bonds whose first
    /// disk it owns and the carried shear of the unbonded pairs whose first
    /// disk it owns.
    pub fn gather_store(&mut self, everywhere: bool) {
        let w = &self.world;
        let mut out = Vec::new();
        let (nb, c) = (w.bonds.len(), &w.contacts);
        let pairs: Vec<usize> = (nb..c.len()).filter(|&k| self.owned[c.i[k] as usize] && c.shear[k] != 0.0).collect();
        let bonds: Vec<usize> = (0..nb).filter(|&b| self.owned[c.i[b] as usize]).collect();
        out.extend([to_f64(self.owned_local.len()), to_f64(bonds.len()), to_f64(pairs.len())]);
        for &k in &self.owned_local {
            out.push(self.gid[k as usize] as f64);
            out.extend(w.disks.motion(k as usize));
        }
        let reference = |b: usize| w.bonds.ref_overlap.at(b);
        // Frequency-independent damping's memory rides with its bond.
        let relaxation = w.bonds.relaxation.as_ref();
        let (width, acting) = relaxation.map_or((0, false), |r| (r.width(), r.active));
        for &b in &bonds {
            let [s, m] = w.bonds.state[b];
            out.extend([self.bond_gid[b] as f64, s, m, w.bonds.broken[b] as u8 as f64, reference(b)]);
            if let Some(r) = relaxation {
                out.extend_from_slice(&r.memory[b * width..(b + 1) * width]);
            }
        }
        for &k in &pairs {
            out.extend([self.gid[c.i[k] as usize] as f64, self.gid[c.j[k] as usize] as f64, c.shear[k]]);
        }
        let all = if everywhere {
            self.bytes_sent += 8 * out.len() as u64 * (self.comm.size() as u64 - 1);
            self.comm.all_gather(&out)
        } else {
            if self.comm.rank() != 0 {
                self.bytes_sent += 8 * out.len() as u64;
            }
            self.comm.gather(&out)
        };
        drop(out);
        let st = &mut self.store;
        if let Some(r) = st.bonds.relaxation.as_mut() {
            // (A static stage's end starts the mechanisms on every rank alike.)
            r.active = acting;
        }
        self.shear.clear();
        for m in &all {
            let (nd, nbonds, np) = (from_f64(m[0]), from_f64(m[1]), from_f64(m[2]));
            let mut at = 3;
            for _ in 0..nd {
                st.disks.set_motion(from_f64(m[at]), &m[at + 1..at + MOTION]);
                at += MOTION;
            }
            for _ in 0..nbonds {
                let b = from_f64(m[at]);
                st.bonds.state[b] = [m[at + 1], m[at + 2]];
                st.bonds.broken[b] = m[at + 3] != 0.0;
                // The layers relax the bonds' reference overlaps as the run goes.
                if let BondValues::PerBond(r) = &mut st.bonds.ref_overlap {
                    r[b] = m[at + 4];
                }
                at += BOND;
                if let Some(r) = st.bonds.relaxation.as_mut() {
                    r.memory[b * width..(b + 1) * width].copy_from_slice(&m[at..at + width]);
                    at += width;
                }
            }
            for _ in 0..np {
                self.shear.push((m[at] as u32, m[at + 1] as u32, m[at + 2]));
                at += 3;
            }
        }
        self.shear.sort_unstable_by_key(|&(i, j, _)| (i, j));
        st.t = self.world.t;
        st.step = self.world.step;
    }

    /// At a neighbour rebuild: the store made current, the disks dealt again.
    pub fn rebuild(&mut self) -> Result<(), String> {
        self.gather_store(true);
        self.gather_stages();
        self.deal()
    }

    /// Makes the whole model's stages current with what their twins carry
    /// (`Stage::carried`): every rank sends the entries of the disks it
    /// owns and of the bonds whose first disk it owns.
    pub fn gather_stages(&mut self) {
        let mut out = Vec::new();
        let mut scalars = Vec::new();
        // Each stage's numbers per entry (a twin's are its whole-model stage's).
        let mut widths = Vec::new();
        let (gid, owned, bond_gid, first) = (&self.gid, &self.owned, &self.bond_gid, &self.world.contacts.i);
        let mut n = 0usize;
        visit(&self.plan.stages, &mut |s| {
            let carried = s.carried();
            widths.push(carried.as_ref().map_or(0, |c| c.width));
            if let Some(c) = carried {
                if !c.values.is_empty() {
                    let entries: Vec<(u32, bool)> = match &c.keys {
                        Keys::Disks(k) => k.iter().map(|&k| (gid[k as usize], owned[k as usize])).collect(),
                        Keys::Bonds(b) => b.iter().map(|&b| (bond_gid[b as usize], owned[first[b as usize] as usize])).collect(),
                    };
                    for (e, &(key, mine)) in entries.iter().enumerate() {
                        if mine {
                            out.extend([n as f64, key as f64]);
                            out.extend_from_slice(&c.values[e * c.width..(e + 1) * c.width]);
                        }
                    }
                }
                scalars.push((n, c.scalars));
            }
            n += 1;
        });
        if scalars.is_empty() {
            return;
        }
        self.bytes_sent += 8 * out.len() as u64 * (self.comm.size() as u64 - 1);
        let all = self.comm.all_gather(&out);
        let mut n = 0usize;
        visit_mut(&mut self.template.stages, &mut |s| {
            if let Some(c) = s.carried() {
                let keys = match &c.keys {
                    Keys::Disks(k) | Keys::Bonds(k) => k,
                };
                let place: std::collections::HashMap<u32, usize> = keys.iter().enumerate().map(|(e, &k)| (k, e)).collect();
                let mut values = if c.values.len() == keys.len() * c.width { c.values } else { Vec::new() };
                for m in &all {
                    let mut at = 0;
                    while at < m.len() {
                        let (stage, key) = (from_f64(m[at]), m[at + 1] as u32);
                        let w = widths[stage];
                        if stage == n {
                            if values.is_empty() {
                                values = vec![0.0; keys.len() * c.width];
                            }
                            let e = place[&key];
                            values[e * c.width..(e + 1) * c.width].copy_from_slice(&m[at + 2..at + 2 + w]);
                        }
                        at += 2 + w;
                    }
                }
                let own = scalars.iter().find(|(k, _)| *k == n).map(|(_, v)| v.clone()).unwrap_or_default();
                s.set_carried(values, &own);
            }
            n += 1;
        });
    }

    /// The largest squared distance an owned disk has moved since the last rebuild.
    pub fn moved2(&self) -> f64 {
        let d = &self.world.disks;
        let mut m = 0.0f64;
        for (p, &k) in self.reference.iter().zip(&self.owned_local) {
            let (dx, dy) = (d.x[k as usize] - p[0], d.y[k as usize] - p[1]);
            m = m.max(dx * dx + dy * dy);
        }
        m
    }

    /// Whether a disk moved `moved2` (the largest, over every rank) calls
    /// for the neighbour rebuild one process would make.
    pub fn rebuild_due(&self, moved2: f64) -> bool {
        moved2 > self.half_skin * self.half_skin
    }

    /// One step of the rank's plan, the ghosts refreshed before each stage
    /// that reads them mid-step (`Stage::reads_others`). Every rank goes
    /// through every refresh, even past a stage that failed (the others
    /// wait for it there): the failure is said after the step.
    pub fn step(&mut self, ctx: &mut crate::stage::Context) -> Result<(), crate::model::StepError> {
        let mut result = Ok(());
        for k in 0..self.plan.stages.len() {
            if self.plan.stages[k].reads_others() {
                self.refresh_ghosts();
            }
            if result.is_ok() {
                let began = Instant::now();
                result = self.plan.stages[k].apply(&mut self.world, ctx);
                self.plan.timers[k] += began.elapsed();
            }
        }
        if result.is_ok() {
            self.world.t += self.world.dt;
            self.world.step += 1;
        }
        result
    }

    /// Sends the neighbours their ghosts' positions, velocities and spins
    /// (mid-step, before a stage that reads them).
    pub fn refresh_ghosts(&mut self) {
        self.end_step(&[], false);
    }

    /// The step's one exchange: every rank's `status` to every rank (the
    /// largest of each comes back), the ghosts to their holders, and the
    /// motion of the owned disks the monitors read to rank 0 (with
    /// `watched`), which writes them into its store. Each rank knows what
    /// each sends it (the lists are fixed between rebuilds): one
    /// collective, no counts to trade.
    pub fn end_step(&mut self, status: &[f64], with_monitors: bool) -> Vec<f64> {
        let began = Instant::now();
        let size = self.comm.size();
        let d = &self.world.disks;
        let mut sends: Vec<Vec<f64>> = Vec::with_capacity(size);
        for (r, l) in self.send.iter().enumerate() {
            let mut v = Vec::with_capacity(status.len() + GHOST * l.len());
            v.extend_from_slice(status);
            for &k in l {
                let k = k as usize;
                v.extend([d.x[k], d.y[k], d.vx[k], d.vy[k], d.spin[k]]);
            }
            if r == 0 && with_monitors {
                for &(g, k) in &self.watched_owned {
                    v.push(g as f64);
                    v.extend(d.motion(k as usize));
                }
            }
            sends.push(v);
        }
        let me = self.comm.rank();
        let counts: Vec<usize> = (0..size)
            .map(|r| {
                let monitors = if me == 0 && with_monitors { MOTION * self.watched_by[r] } else { 0 };
                status.len() + GHOST * self.recv[r].len() + monitors
            })
            .collect();
        self.bytes_sent += 8 * sends.iter().enumerate().filter(|(r, _)| *r != me).map(|(_, s)| s.len() as u64).sum::<u64>();
        let got = self.comm.exchange_known(&sends, &counts);
        let mut top = status.to_vec();
        let d = &mut self.world.disks;
        for (r, m) in got.iter().enumerate() {
            for (t, v) in top.iter_mut().zip(&m[..status.len()]) {
                *t = t.max(*v);
            }
            let m = &m[status.len()..];
            for (n, &k) in self.recv[r].iter().enumerate() {
                let k = k as usize;
                let v = &m[GHOST * n..GHOST * n + GHOST];
                [d.x[k], d.y[k], d.vx[k], d.vy[k], d.spin[k]] = [v[0], v[1], v[2], v[3], v[4]];
            }
            if me == 0 && with_monitors {
                for e in m[GHOST * self.recv[r].len()..].chunks_exact(MOTION) {
                    self.store.disks.set_motion(from_f64(e[0]), &e[1..]);
                }
            }
        }
        self.wait += began.elapsed();
        top
    }

    /// Disks owned and held as ghosts on this rank.
    pub fn counts(&self) -> (usize, usize) {
        (self.owned_local.len(), self.gid.len() - self.owned_local.len())
    }
}

/// How far beyond its slab a rank holds ghosts: a pair is listed when
/// closer than r_i + r_j + skin.
pub fn ghost_margin(w: &World, skin: f64) -> f64 {
    2.0 * w.disks.r_max() + skin
}

/// What rank `r` holds of `w` when its disks are at `at` along the split
/// axis and dealt to `owner`: which disks (its own, and the ghosts within
/// `margin` of its slab or bonded to one of its own) and which bonds
/// (those with a disk of its own).
pub fn holds(split: &Split, w: &World, margin: f64, at: &[f64], owner: &[usize], r: usize) -> (Vec<bool>, Vec<u32>) {
    let mut local: Vec<bool> = (0..at.len()).map(|k| owner[k] == r || split.near(r, at[k], margin)).collect();
    let nb = w.bonds.len();
    let mut bonds = Vec::new();
    for b in 0..nb {
        let (i, j) = (w.contacts.i[b] as usize, w.contacts.j[b] as usize);
        if owner[i] == r || owner[j] == r {
            local[i] = true;
            local[j] = true;
            bonds.push(b as u32);
        }
    }
    (local, bonds)
}

/// Unbonded pairs with their carried shear, for a neighbour rebuild to
/// take up (`NeighbourGrid::rebuild` keeps the shear of the pairs it finds).
fn carry_pairs(c: &mut Contacts, pairs: impl Iterator<Item = (u32, u32, f64)>) {
    c.set_law(crate::model::contacts::UnbondedLaw::PerContact);
    for (i, j, s) in pairs {
        c.i.push(i);
        c.j.push(j);
        c.shear.push(s);
        c.kn.push(0.0);
        c.ks.push(0.0);
        c.friction.push(0.0);
        c.free_out.push([0.0; 3]);
    }
}

impl Share {
    /// Writes `dir/checkpoint.bin` as one process writes it, at rank 0:
    /// the whole model made current (its contact list as a rebuild now
    /// makes it, with the pairs' carried shear) and the whole model's
    /// stages. Every rank calls it.
    pub fn write_checkpoint(
        &mut self,
        dir: &std::path::Path,
        scene: &crate::scene::Scene,
        c: &mut crate::plan::compile::Compiled,
        recorder: Option<&mut crate::io::record::Recorder>,
        begun: &crate::plan::checkpoint::RunStart,
    ) -> Result<(), String> {
        self.gather_store(true);
        self.gather_stages();
        let Some(recorder) = recorder else { return Ok(()) };
        carry_pairs(&mut self.store.contacts, self.shear.iter().copied());
        for s in self.template.stages.iter_mut() {
            if let Some(n) = (s.as_mut() as &mut dyn std::any::Any).downcast_mut::<crate::plan::engines::NeighbourUpdate>() {
                n.grid.rebuild(&self.store.disks, self.store.period.as_ref(), &mut self.store.contacts, n.first, &n.pairs);
            }
        }
        std::mem::swap(&mut c.world, &mut self.store);
        std::mem::swap(&mut c.plan, &mut self.template);
        let written = crate::plan::checkpoint::write(dir, scene, c, recorder, begun);
        std::mem::swap(&mut c.world, &mut self.store);
        std::mem::swap(&mut c.plan, &mut self.template);
        self.drop_store_pairs();
        written.map(|_| ())
    }
}
