//! The readers of each kind of block (material, pack, wave, boundary,
//! monitor, callback, run) into their scene structures.

use super::Checker;
use crate::diag::{num, Diag, Span};
use crate::lang::ast::Block;
use crate::lang::fields::{keyword, number, numbers, reference, Fields};
use crate::lang::kinds::SideFacts;
use crate::lang::units::Dim;
use crate::lang::value::{Quantity as Q, Value, ValueKind};
use crate::model::DiskField;
use crate::scene::*;

const BLOCK_FIELDS_MATERIAL: &[&str] = &["density", "disk_density", "E_c", "kappa", "friction"];
const BLOCK_FIELDS_BOND: &[&str] = &["E_b", "kappa", "radius_mult", "tensile_strength", "shear_strength", "cohesion", "friction_angle"];
/// The fields every boundary block has; each kind adds its own (`KindReader::fields`).
const BOUNDARY_FIELDS_COMMON: &[&str] = &["kind", "beta_p", "beta_s", "cp", "cs", "rho", "input", "input_s", "consistent_mass", "motion"];
const BLOCK_FIELDS_MONITOR: &[&str] = &["at", "group", "outcrop", "record", "every", "per_disk_peaks"];
const BLOCK_FIELDS_RUN: &[&str] = &["duration", "dt", "safety", "damping", "skin", "force_dt"];
pub(super) const SIDES: &[&str] = &["left", "right", "bottom", "top"];

/// A wave speed field: a velocity, or the word `measured`; left out, eq.
/// 11's `estimate`, measured when `measured_by_default`.
fn speed(f: &mut Fields, key: &str, estimate: f64, measured_by_default: bool) -> Result<(f64, bool), Diag> {
    let Some(v) = f.value(key)? else { return Ok((estimate, measured_by_default)) };
    if v.word.as_deref() == Some("measured") || matches!(&v.kind, ValueKind::Word(w) | ValueKind::Str(w) if w == "measured") {
        return Ok((estimate, true));
    }
    let c = number(&v, Dim::VELOCITY, &format!("`{key}`"))?;
    if c <= 0.0 {
        return Err(Diag::at(v.span, format!("`{key}` must be positive, got {}", num(c))).with_help("or `measured`: measured on the pack"));
    }
    Ok((c, false))
}

impl Checker {
    pub(super) fn block_name(&self, b: &Block, kind: &str) -> Result<String, Diag> {
        b.name
            .as_ref()
            .map(|n| n.name.clone())
            .ok_or_else(|| Diag::at(b.kind.span, format!("a {kind} block needs a name, e.g. `{kind} NAME {{ ... }}`")))
    }

    pub(super) fn material(&self, b: &Block) -> Result<Material, Diag> {
        let name = self.block_name(b, "material")?;
        let mut f = Fields::new(b, &self.env, format!("material `{name}`"))?;
        let density = match (f.has("density"), f.has("disk_density")) {
            (true, true) => return Err(Diag::at(b.span, "give either `density` (bulk) or `disk_density`, not both")),
            (_, true) => Density::Disk(f.positive("disk_density", Dim::DENSITY, None, false)?),
            _ => Density::Bulk(f.positive("density", Dim::DENSITY, None, false)?),
        };
        let e_c = f.positive("E_c", Dim::PRESSURE, None, false)?;
        let kappa = f.positive("kappa", Dim::NONE, Some(1.0), false)?;
        let friction = f.positive("friction", Dim::NONE, Some(0.0), true)?;
        f.finish(BLOCK_FIELDS_MATERIAL)?;
        let (mut bond, mut damping) = (None, None);
        let mut seen: Vec<&str> = Vec::new();
        for nb in &b.nested {
            if seen.contains(&nb.kind.name.as_str()) {
                return Err(Diag::at(nb.kind.span, format!("a second `{}` block in material `{name}`", nb.kind.name)));
            }
            seen.push(&nb.kind.name);
            if nb.kind.name == "damping" {
                damping = super::damping::material_damping(nb, &self.env, &name)?;
                continue;
            }
            if nb.kind.name != "bond" {
                return Err(Diag::at(nb.kind.span, format!("unknown block `{}` in a material", nb.kind.name))
                    .suggest(&nb.kind.name, ["bond", "damping"]));
            }
            let mut g = Fields::new(nb, &self.env, "the bond block")?;
            let (e_b, kappa, radius_mult) = (
                g.positive("E_b", Dim::PRESSURE, None, false)?,
                g.positive("kappa", Dim::NONE, Some(1.0), false)?,
                g.positive("radius_mult", Dim::NONE, Some(1.0), false)?,
            );
            let strengths = super::strength::bond_strengths(&mut g)?;
            bond = Some(BondSpec { e_b, kappa, radius_mult, ..strengths });
            g.finish(BLOCK_FIELDS_BOND)?;
        }
        Ok(Material { name, density, e_c, kappa, friction, bond, damping, span: b.span })
    }

    pub(super) fn selector(&self, v: &Value) -> Result<Selector, Diag> {
        match &v.kind {
            // Taken literally, like every keyword, even if a param is called `all`.
            _ if v.word.as_deref() == Some("all") => Ok(Selector::All),
            ValueKind::Call(n, args) => match (n.as_str(), args.len()) {
                ("side", 1) => Ok(Selector::Side(Side::parse(&keyword(&args[0], SIDES, "side")?).unwrap())),
                ("box", 4) => {
                    let b: Vec<f64> = args.iter().map(|a| number(a, Dim::LENGTH, "box")).collect::<Result<_, _>>()?;
                    if b[2] < b[0] || b[3] < b[1] {
                        return Err(Diag::at(v.span, "box must be (x0, y0, x1, y1) with x1 >= x0 and y1 >= y0"));
                    }
                    Ok(Selector::Box([b[0], b[1], b[2], b[3]]))
                }
                ("nearest", 2) => Ok(Selector::Nearest([number(&args[0], Dim::LENGTH, "x")?, number(&args[1], Dim::LENGTH, "y")?])),
                _ => Err(Diag::at(v.span, format!("unknown group selector `{n}` with {} argument(s)", args.len()))
                    .suggest(n, ["side", "box", "nearest"])
                    .or_help("a group is all, side(left), box(x0, y0, x1, y1) or nearest(x, y)".into())),
            },
            _ => Err(Diag::at(v.span, "expected a group selector: all, side(left), box(x0, y0, x1, y1) or nearest(x, y)")),
        }
    }

    /// The `periodic` axes of a pack, and the brick it is then tiled from.
    /// A lattice repeats every `spacing`, so its period is a whole number
    /// of columns (at least 3); a pbrick pack's box must be a whole number
    /// of bricks along a periodic axis (the default brick is chosen so),
    /// and a Pattern C row may not lie on a periodic side.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn periodic(
        &self,
        f: &mut Fields,
        pattern: Pattern,
        region: [f64; 4],
        radius: f64,
        spacing: f64,
        brick: [f64; 2],
        rows: &[Side],
        mean_r: f64,
    ) -> Result<([bool; 2], [f64; 2]), Diag> {
        let mut axes = [false; 2];
        let mut brick = brick;
        let Some(vs) = f.list("periodic")? else { return Ok((axes, brick)) };
        let given_brick = f.has("brick");
        for v in &vs {
            let axis = match keyword(v, &["x", "y", "none"], "axis")?.as_str() {
                "x" => 0,
                "y" => 1,
                _ => continue, // `none`: so `if(...)` can switch a pack's period off
            };
            axes[axis] = true;
            let side = region[axis + 2] - region[axis];
            let name = ["x", "y"][axis];
            if pattern == Pattern::A {
                let n = crate::assembly::lattice::count(side, radius, spacing);
                if n < 3 {
                    return Err(Diag::at(
                        v.span,
                        format!("a lattice periodic along {name} needs at least 3 disks along it, the box holds {n}"),
                    ));
                }
                continue;
            }
            let sides = if axis == 0 { [Side::Left, Side::Right] } else { [Side::Bottom, Side::Top] };
            if pattern == Pattern::C && sides.iter().any(|s| rows.contains(s)) {
                return Err(Diag::at(
                    v.span,
                    format!(
                        "a Pattern C pack periodic along {name} can have no row on the {} or {} side",
                        sides[0].name(),
                        sides[1].name()
                    ),
                )
                .with_help("give `rows = ...` without those sides"));
            }
            if !given_brick {
                brick[axis] = side / (side / (24.0 * mean_r)).ceil();
            }
            let tiles = side / brick[axis];
            if (tiles - tiles.round()).abs() > 1e-9 * tiles.max(1.0) {
                return Err(Diag::at(
                    v.span,
                    format!(
                        "periodic along {name}: the box ({side}) must be a whole number of bricks ({} here); e.g. a brick of {}",
                        brick[axis],
                        side / tiles.round().max(1.0)
                    ),
                ));
            }
        }
        Ok((axes, brick))
    }

    /// A boundary block; `mat` is the side's pack's material, `random_side`
    /// whether that pack is a random one (Pattern B or C). The fields every
    /// boundary has are read here, the kind's own by its reader; the other
    /// kinds' fields are evaluated and left (so `--set` can switch a
    /// scene's boundary kind).
    pub(super) fn boundary(
        &self,
        b: &Block,
        mat: &Material,
        random_side: bool,
        find_wave: &dyn Fn(&Value) -> Result<usize, Diag>,
    ) -> Result<Boundary, Diag> {
        let Some(side_name) = &b.name else {
            return Err(Diag::at(b.kind.span, "a boundary block names its side, e.g. `boundary right { kind = viscous }`"));
        };
        let side = Side::parse(&side_name.name).ok_or_else(|| {
            Diag::at(side_name.span, format!("unknown side `{}`", side_name.name)).suggest(&side_name.name, SIDES.iter().copied())
        })?;
        let mut f = Fields::new(b, &self.env, format!("boundary `{}`", side.name()))?;
        let kv = f.required("kind")?;
        let names: Vec<&str> = self.kinds.iter().map(|k| k.name()).collect();
        let word = keyword(&kv, &names, "boundary kind")?;
        let reader = self.kinds.iter().find(|k| k.name() == word).expect("a word keyword() allowed");
        let written = |f: &Fields, key: &str| f.has(key) && f.peek_word(key).as_deref() != Some("measured");
        let per_material = !written(&f, "rho") && !written(&f, "cp") && !written(&f, "cs");
        let rho = f.positive("rho", Dim::DENSITY, Some(mat.nominal_density()), false)?;
        // `measured` (or left out where eq. 11 is only an estimate: cp on a
        // random pack, cs on every pack): measured on the side's pack before
        // the compile; eq. 11's value stands in until then.
        let (cp_eq11, cs_eq11) = mat.eq11_speeds(rho);
        let (cp, cp_measured) = speed(&mut f, "cp", cp_eq11, random_side)?;
        let (cs, cs_measured) = speed(&mut f, "cs", cs_eq11, true)?;
        // The param behind beta_p, if it is one: `demwave calibrate` sets it.
        let beta_p_param = f.peek_word("beta_p").filter(|w| self.env.values.contains_key(w));
        let beta_s_param = f.peek_word("beta_s").filter(|w| self.env.values.contains_key(w));
        let beta_p = f.positive("beta_p", Dim::NONE, Some(1.0), true)?;
        let beta_s = f.positive("beta_s", Dim::NONE, Some(1.0), true)?;
        let input_n = f.value("input")?.map(|v| find_wave(&v)).transpose()?;
        let input_s = f.value("input_s")?.map(|v| find_wave(&v)).transpose()?;
        let motion = match f.value("motion")? {
            Some(v) if input_n.is_none() && input_s.is_none() => {
                return Err(Diag::at(v.span, "`motion` says what the boundary's input is: give an `input` or `input_s` wave"))
            }
            Some(v) => match keyword(&v, InputMotion::NAMES, "input motion")?.as_str() {
                "outcrop" => InputMotion::Outcrop,
                "within" => InputMotion::Within,
                _ => InputMotion::Incident,
            },
            None => InputMotion::Incident,
        };
        let consistent_mass = f.boolean("consistent_mass", false)?;
        let facts = SideFacts { side, material: mat, cp, span: b.span, kind_span: kv.span };
        let kind = reader.read(&mut f, &facts)?;
        let known = self.boundary_fields();
        for key in &known[BOUNDARY_FIELDS_COMMON.len()..] {
            let _ = f.value(key)?;
        }
        f.finish(&known)?;
        if consistent_mass && !reader.takes_input() {
            // A free-field side disk is a whole cell: the column's seam force stands for the ground beyond it.
            return Err(Diag::at(b.span, format!("`consistent_mass` applies to a {} boundary", self.input_kinds())));
        }
        if !reader.takes_input() && (input_n.is_some() || input_s.is_some()) {
            return Err(Diag::at(b.span, format!("only a {} boundary takes an incident wave (`input`)", self.input_kinds())));
        }
        let has_dashpots = kind.has_dashpots();
        Ok(Boundary {
            side,
            kind,
            beta_p,
            beta_s,
            cp,
            cs,
            rho,
            input_n,
            input_s,
            motion,
            beta_p_param,
            beta_s_param,
            consistent_mass,
            // Only a side with dashpots uses them.
            cp_measured: cp_measured && has_dashpots,
            cs_measured: cs_measured && has_dashpots,
            per_material,
            by_material: Vec::new(),
            span: b.span,
            kind_span: kv.span,
        })
    }

    /// Every field a boundary block may hold: the common ones, then each
    /// kind's, in the kinds' order.
    fn boundary_fields(&self) -> Vec<&'static str> {
        let mut known: Vec<&'static str> = BOUNDARY_FIELDS_COMMON.to_vec();
        for key in self.kinds.iter().flat_map(|k| k.fields().iter().copied()) {
            if !known.contains(&key) {
                known.push(key);
            }
        }
        known
    }

    /// The kinds that take an input wave, for messages ("viscous or viscous_spring").
    fn input_kinds(&self) -> String {
        let names: Vec<&str> = self.kinds.iter().filter(|k| k.takes_input()).map(|k| k.name()).collect();
        match names.split_last() {
            Some((last, [])) => last.to_string(),
            Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
            None => "(no kind)".into(),
        }
    }

    pub(super) fn monitor(&self, b: &Block, find_group: &dyn Fn(&str, Span) -> Result<usize, Diag>) -> Result<Monitor, Diag> {
        let name = self.block_name(b, "monitor")?;
        let mut f = Fields::new(b, &self.env, format!("monitor `{name}`"))?;
        let outcrop = f.value("outcrop")?;
        let target = match (f.value("at")?, f.value("group")?) {
            (Some(_), Some(g)) => return Err(Diag::at(g.span, "a monitor takes `at` or `group`, not both")),
            (a, g) if outcrop.is_some() && (a.is_some() || g.is_some()) => {
                return Err(Diag::at(a.or(g).unwrap().span, "a monitor takes `outcrop`, `at` or `group`, one of them"))
            }
            (None, None) if outcrop.is_some() => {
                let v = outcrop.unwrap();
                MonitorTarget::Outcrop(Side::parse(&keyword(&v, SIDES, "side")?).unwrap())
            }
            (Some(at), None) => {
                let p = numbers(&at, 2, Dim::LENGTH, "at (x, y)")?;
                MonitorTarget::Point([p[0], p[1]])
            }
            (None, Some(g)) => {
                let (gn, span) = reference(&g, "group")?;
                MonitorTarget::Group(find_group(&gn, span)?)
            }
            (None, None) => MonitorTarget::Global,
        };
        let rec = match f.list("record")? {
            Some(rec) => rec,
            None => return Err(f.missing("record")),
        };
        let mut record = Vec::new();
        for v in &rec {
            let q = Quantity::parse(&keyword(v, Quantity::NAMES, "monitor quantity")?).unwrap();
            let global = matches!(target, MonitorTarget::Global);
            if matches!(target, MonitorTarget::Outcrop(_))
                && !matches!(q, Quantity::Disk(DiskField::Vx | DiskField::Vy | DiskField::Ux | DiskField::Uy) | Quantity::Ax | Quantity::Ay)
            {
                return Err(Diag::at(
                    v.span,
                    format!("an outcrop monitor records the input's motion (vx, vy, ux, uy, ax, ay), not `{}`", q.name()),
                ));
            }
            let counts_cracks = matches!(q, Quantity::Cracks(_));
            if counts_cracks && !matches!(target, MonitorTarget::Global | MonitorTarget::Group(_)) {
                return Err(Diag::at(v.span, format!("`{}` counts broken bonds: record it for a group or the whole model", q.name())));
            }
            if !counts_cracks && q.is_energy() != global {
                let m = if global {
                    format!("`{}` needs a disk: give `at = (x, y)` or `group = NAME`", q.name())
                } else {
                    format!("`{}` is a whole-model quantity; record it in a monitor without `at` or `group`", q.name())
                };
                return Err(Diag::at(v.span, m));
            }
            if record.contains(&q) {
                return Err(Diag::at(v.span, format!("`{}` is recorded twice", q.name())));
            }
            record.push(q);
        }
        let every = f.positive("every", Dim::NONE, Some(1.0), false)?;
        if every.fract() != 0.0 {
            return Err(Diag::at(b.span, "`every` is a whole number of steps"));
        }
        let per_disk_peaks = f.boolean("per_disk_peaks", false)?;
        if per_disk_peaks && !matches!(target, MonitorTarget::Group(_)) {
            return Err(Diag::at(b.span, "`per_disk_peaks` needs a group monitor (`group = NAME`)"));
        }
        f.finish(BLOCK_FIELDS_MONITOR)?;
        Ok(Monitor { name, target, record, every: every as u64, per_disk_peaks, span: b.span })
    }

    pub(super) fn callback(&self, b: &Block) -> Result<Callback, Diag> {
        let name = self.block_name(b, "callback")?;
        let mut f = Fields::new(b, &self.env, format!("callback `{name}`"))?;
        let sv = f.required("script")?;
        let file = match &sv.kind {
            ValueKind::Str(s) => s.clone(),
            _ => return Err(Diag::at(sv.span, "`script` is a file name in quotes, e.g. script = \"boundary.rhai\"")),
        };
        let script = self.dir.join(&file);
        if !script.is_file() {
            return Err(Diag::at(sv.span, format!("script file `{file}` not found (looked for {})", script.display())));
        }
        if self.access.is_confined() {
            self.access.check(&script).map_err(|e| Diag::at(sv.span, format!("script file `{file}`: {e}")))?;
        }
        let fv = f.required("function")?;
        // A text param may name the function (so `--set` can switch laws).
        let function = match &fv.kind {
            ValueKind::Str(s) => s.clone(),
            ValueKind::Word(w) => w.clone(),
            _ => return Err(Diag::at(fv.span, "`function` is the name of a function in the script")),
        };
        let at = match f.value("at")? {
            None => CallbackAt::Step,
            Some(v) => match keyword(&v, &["step", "start", "static_end", "end"], "callback time")?.as_str() {
                "step" => CallbackAt::Step,
                "start" => CallbackAt::Start,
                "static_end" => CallbackAt::StaticEnd,
                _ => CallbackAt::End,
            },
        };
        let every = f.positive("every", Dim::NONE, Some(1.0), false)?;
        if every.fract() != 0.0 {
            return Err(Diag::at(b.span, "`every` is a whole number of steps"));
        }
        let timeout = f.positive("timeout", Dim::TIME, Some(DEFAULT_TIMEOUT_SECONDS), false)?;
        f.finish(&["script", "function", "at", "every", "timeout"])?;
        Ok(Callback { name, script, function, at, every: every as u64, timeout, span: b.span })
    }

    pub(super) fn run(&self, b: &Block) -> Result<Run, Diag> {
        let mut f = Fields::new(b, &self.env, "the run block")?;
        let duration = f.positive("duration", Dim::TIME, None, false)?;
        let safety = f.positive("safety", Dim::NONE, Some(crate::physics::timestep::DEFAULT_SAFETY), false)?;
        let force = f.boolean("force_dt", false)?;
        let dt = match f.value("dt")? {
            None => TimeStep::Auto { safety },
            Some(v) => match &v.kind {
                _ if v.word.as_deref() == Some("auto") => TimeStep::Auto { safety },
                _ if v.word.as_deref() == Some("bound") => TimeStep::Bound { safety },
                ValueKind::Call(n, args) if n == "auto" && args.len() == 1 => {
                    TimeStep::Auto { safety: number(&args[0], Dim::NONE, "safety factor")? }
                }
                ValueKind::Num(Q { .. }) => {
                    let dt = number(&v, Dim::TIME, "`dt`")?;
                    if dt <= 0.0 {
                        return Err(Diag::at(v.span, "`dt` must be positive"));
                    }
                    TimeStep::Fixed { dt, force }
                }
                _ => return Err(Diag::at(v.span, "`dt` is `auto`, `auto(safety)`, `bound` or a time step in seconds")),
            },
        };
        if let TimeStep::Auto { safety } | TimeStep::Bound { safety } = dt {
            if !(safety > 0.0 && safety < 1.0) {
                return Err(Diag::at(b.span, format!("the safety factor must be between 0 and 1, got {safety}")));
            }
        }
        let damping = f.positive("damping", Dim::NONE, Some(0.0), true)?;
        if damping >= 1.0 {
            return Err(Diag::at(b.span, "local damping must be below 1"));
        }
        let skin = if f.has("skin") { Some(f.positive("skin", Dim::LENGTH, None, true)?) } else { None };
        f.finish(BLOCK_FIELDS_RUN)?;
        Ok(Run { duration, dt, damping, skin, span: b.span })
    }
}
