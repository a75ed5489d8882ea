//! Script access to a model: time, group queries as arrays or reductions,
//! bulk writes, single disks, waves, monitor histories. Shared by callbacks
//! (`Sim`) and the REPL (`Session`).

use rhai::{Array, Dynamic, Engine, EvalAltResult, Map};

use crate::diag::closest;
use crate::io::record::Recorder;
use crate::model::{DiskField, World};
use crate::scene::{ParamValue, Wave};

pub type Fallible<T> = Result<T, Box<EvalAltResult>>;

/// A model as seen from a script.
pub struct WorldView<'a> {
    pub world: &'a mut World,
    pub groups: &'a [(String, Vec<u32>)],
    pub waves: &'a [Wave],
    /// The scene's params after `--set` overrides.
    pub params: &'a [(String, ParamValue)],
    pub recorder: Option<&'a Recorder>,
}

pub trait WorldAccess: Clone + 'static {
    fn with<R>(&self, f: impl FnOnce(&mut WorldView) -> Fallible<R>) -> Fallible<R>;
}

pub fn members<'a>(v: &'a WorldView, g: &str) -> Fallible<&'a [u32]> {
    match v.groups.iter().find(|(n, _)| n == g) {
        Some((_, m)) => Ok(m),
        None => {
            let hint = closest(g, v.groups.iter().map(|(n, _)| n.as_str())).map(|c| format!("; did you mean `{c}`?")).unwrap_or_default();
            Err(format!("unknown group `{g}`{hint}").into())
        }
    }
}

pub fn to_array(v: impl IntoIterator<Item = f64>) -> Array {
    v.into_iter().map(Dynamic::from_float).collect()
}

pub fn as_f64(d: &Dynamic) -> Fallible<f64> {
    if let Ok(f) = d.as_float() {
        Ok(f)
    } else if let Ok(i) = d.as_int() {
        Ok(i as f64)
    } else {
        Err(format!("expected a number, got {}", d.type_name()).into())
    }
}

/// One value per disk: a number (the same for all) or an array of `n`.
pub fn per_disk(d: &Dynamic, n: usize, what: &str) -> Fallible<Vec<f64>> {
    if d.is_array() {
        let a = d.clone().into_array().unwrap();
        if a.len() != n {
            return Err(format!("{what}: the array has {} values for {n} disks", a.len()).into());
        }
        a.iter().map(as_f64).collect()
    } else {
        Ok(vec![as_f64(d)?; n])
    }
}

/// The world API's names besides each field's (`x`, `mean_x`, `sum_x`, `peak_abs_x`, ...).
const WORLD_NAMES: &[&str] = &[
    "t",
    "step",
    "dt",
    "disks",
    "count",
    "groups",
    "indices",
    "add_force_x",
    "add_force_y",
    "set_vx",
    "set_vy",
    "set_dashpot",
    "disk",
    "set_disk_velocity",
    "add_disk_force",
    "wave",
    "param",
    "history",
    "times",
    "last",
    "put",
    "get",
    "log",
];

/// The session's names (`demwave script`, the REPL).
const SESSION_NAMES: &[&str] = &[
    "scene",
    "run",
    "peak",
    "peak_time",
    "peak_in",
    "names",
    "summary",
    "wall_seconds",
    "steps",
    "out",
    "set",
    "params",
    "run_to",
    "reset",
    "plan",
    "save",
    "print",
    "ratio_iteration",
    "secant_iteration",
    "reflection_ratio",
    "window",
    "max_abs",
    "save_csv",
];

/// Every name this API registers, for "did you mean" on unknown calls: the
/// world's (each disk field's four from [`DiskField::ALL`]), then the
/// session's, from `scene` on.
pub static API_NAMES: std::sync::LazyLock<Vec<String>> = std::sync::LazyLock::new(|| {
    let fields = DiskField::ALL.iter().map(|f| f.name());
    let per_field = fields
        .clone()
        .map(str::to_string)
        .chain(["mean", "sum", "peak_abs"].iter().flat_map(|p| fields.clone().map(move |f| format!("{p}_{f}"))));
    let (head, tail) = WORLD_NAMES.split_at(7);
    head.iter().map(|n| n.to_string()).chain(per_field).chain(tail.iter().chain(SESSION_NAMES).map(|n| n.to_string())).collect()
});

pub fn register_world_api<T: WorldAccess>(engine: &mut Engine) {
    engine.register_get("t", |s: &mut T| s.with(|v| Ok(v.world.t)));
    engine.register_get("dt", |s: &mut T| s.with(|v| Ok(v.world.dt)));
    engine.register_get("step", |s: &mut T| s.with(|v| Ok(v.world.step as i64)));
    engine.register_get("disks", |s: &mut T| s.with(|v| Ok(v.world.disks.len() as i64)));
    engine.register_fn("groups", |s: &mut T| s.with(|v| Ok(v.groups.iter().map(|(n, _)| Dynamic::from(n.clone())).collect::<Array>())));
    engine.register_fn("count", |s: &mut T, g: &str| s.with(|v| Ok(members(v, g)?.len() as i64)));
    // Disk indices of a group, in the order of the group arrays (for `disk(i)`).
    engine.register_fn("indices", |s: &mut T, g: &str| {
        s.with(|v| Ok(members(v, g)?.iter().map(|&k| Dynamic::from_int(k as i64)).collect::<Array>()))
    });
    for f in DiskField::ALL {
        let name = f.name();
        engine.register_fn(name, move |s: &mut T, g: &str| {
            s.with(|v| {
                let m = members(v, g)?;
                Ok(to_array(m.iter().map(|&k| v.world.disks.field(f, k as usize))))
            })
        });
        engine.register_fn(format!("mean_{name}"), move |s: &mut T, g: &str| {
            s.with(|v| {
                let m = members(v, g)?;
                Ok(m.iter().map(|&k| v.world.disks.field(f, k as usize)).sum::<f64>() / m.len().max(1) as f64)
            })
        });
        engine.register_fn(format!("sum_{name}"), move |s: &mut T, g: &str| {
            s.with(|v| {
                let m = members(v, g)?;
                Ok(m.iter().map(|&k| v.world.disks.field(f, k as usize)).sum::<f64>())
            })
        });
        engine.register_fn(format!("peak_abs_{name}"), move |s: &mut T, g: &str| {
            s.with(|v| {
                let m = members(v, g)?;
                Ok(m.iter().map(|&k| v.world.disks.field(f, k as usize).abs()).fold(0.0, f64::max))
            })
        });
    }
    engine.register_fn("add_force_x", |s: &mut T, g: &str, f: Dynamic| write(s, g, &f, "add_force_x", |w, k, x| w.disks.fx[k] += x));
    engine.register_fn("add_force_y", |s: &mut T, g: &str, f: Dynamic| write(s, g, &f, "add_force_y", |w, k, x| w.disks.fy[k] += x));
    engine.register_fn("set_vx", |s: &mut T, g: &str, f: Dynamic| write(s, g, &f, "set_vx", |w, k, x| w.disks.vx[k] = x));
    engine.register_fn("set_vy", |s: &mut T, g: &str, f: Dynamic| write(s, g, &f, "set_vy", |w, k, x| w.disks.vy[k] = x));
    engine.register_fn("disk", |s: &mut T, i: i64| {
        s.with(|v| {
            let k = disk_index(v.world, i)?;
            let mut m = Map::new();
            for f in DiskField::ALL {
                let name = f.name();
                m.insert(name.into(), Dynamic::from_float(v.world.disks.field(f, k)));
            }
            Ok(m)
        })
    });
    engine.register_fn("set_disk_velocity", |s: &mut T, i: i64, vx: f64, vy: f64| {
        s.with(|v| {
            let k = disk_index(v.world, i)?;
            v.world.disks.vx[k] = vx;
            v.world.disks.vy[k] = vy;
            Ok(())
        })
    });
    engine.register_fn("add_disk_force", |s: &mut T, i: i64, fx: f64, fy: f64| {
        s.with(|v| {
            let k = disk_index(v.world, i)?;
            v.world.disks.fx[k] += fx;
            v.world.disks.fy[k] += fy;
            Ok(())
        })
    });
    engine.register_fn("wave", |s: &mut T, name: &str, t: f64| {
        s.with(|v| match v.waves.iter().find(|w| w.name == name) {
            Some(w) => Ok(w.value(t)),
            None => Err(format!("unknown wave `{name}`").into()),
        })
    });
    engine.register_fn("param", |s: &mut T, name: &str| {
        s.with(|v| match v.params.iter().find(|(n, _)| n == name) {
            Some((_, ParamValue::Number(x))) => Ok(Dynamic::from_float(*x)),
            Some((_, ParamValue::Text(t))) => Ok(Dynamic::from(t.clone())),
            None => {
                let hint =
                    closest(name, v.params.iter().map(|(n, _)| n.as_str())).map(|c| format!("; did you mean `{c}`?")).unwrap_or_default();
                Err(format!("unknown param `{name}`{hint}").into())
            }
        })
    });
    engine.register_fn("history", |s: &mut T, name: &str| s.with(|v| Ok(to_array(column(v.recorder, name)?.iter().copied()))));
    engine.register_fn("last", |s: &mut T, name: &str| s.with(|v| Ok(column(v.recorder, name)?.last().copied().unwrap_or(0.0))));
    engine.register_fn("times", |s: &mut T| s.with(|v| Ok(to_array(v.recorder.map(|r| r.t.clone()).unwrap_or_default()))));
}

fn disk_index(w: &World, i: i64) -> Fallible<usize> {
    if i < 0 || i as usize >= w.disks.len() {
        return Err(format!("disk {i} does not exist (the model has {} disks)", w.disks.len()).into());
    }
    Ok(i as usize)
}

pub fn column<'a>(rec: Option<&'a Recorder>, name: &str) -> Fallible<&'a [f64]> {
    let Some(r) = rec else { return Err("no monitors are recording here".into()) };
    r.column(name).ok_or_else(|| {
        let hint = closest(name, r.names.iter().map(|s| s.as_str())).map(|c| format!("; did you mean `{c}`?")).unwrap_or_default();
        format!("unknown monitor quantity `{name}`{hint}").into()
    })
}

fn write<T: WorldAccess>(s: &mut T, g: &str, vals: &Dynamic, what: &str, f: impl Fn(&mut World, usize, f64)) -> Fallible<()> {
    s.with(|v| {
        let m = members(v, g)?.to_vec();
        let vals = per_disk(vals, m.len(), what)?;
        for (&k, x) in m.iter().zip(vals) {
            f(v.world, k as usize, x);
        }
        Ok(())
    })
}
