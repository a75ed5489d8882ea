//! Script values in a checkpoint: what callbacks keep between calls
//! (`sim.put`) as exact bytes. Numbers, text, booleans, characters,
//! blobs, arrays and maps are kept; a value of any other type (a
//! function pointer, a model handle) cannot be saved, and the checkpoint
//! says which key holds it instead of dropping it.

use rhai::{Array, Blob, Dynamic, Map};

use crate::model::state::{StateReader, StateResult, StateWriter};

/// Deepest nesting read back (a hostile file cannot recurse without end).
const MAX_DEPTH: usize = 64;

/// Why a value cannot be saved, if it cannot.
pub fn unsavable(v: &Dynamic) -> Option<String> {
    if v.is_unit() || v.is_bool() || v.is_int() || v.is_float() || v.is_char() || v.is_string() || v.is_blob() {
        return None;
    }
    if v.is_array() {
        return v.read_lock::<Array>().and_then(|a| a.iter().find_map(unsavable));
    }
    if v.is_map() {
        return v.read_lock::<Map>().and_then(|m| m.iter().find_map(|(k, x)| unsavable(x).map(|why| format!("{k}: {why}"))));
    }
    Some(format!("a value of type {}", v.type_name()))
}

pub fn save(w: &mut StateWriter, v: &Dynamic) {
    if v.is_bool() {
        w.value(1u8);
        w.value(v.as_bool().unwrap_or_default());
    } else if v.is_int() {
        w.value(2u8);
        w.value(v.as_int().unwrap_or_default());
    } else if v.is_float() {
        w.value(3u8);
        w.value(v.as_float().unwrap_or_default());
    } else if v.is_char() {
        w.value(4u8);
        w.value(v.as_char().unwrap_or_default() as u32);
    } else if v.is_string() {
        w.value(5u8);
        w.text(&v.clone().into_string().unwrap_or_default());
    } else if v.is_blob() {
        w.value(6u8);
        w.values(&v.read_lock::<Blob>().map(|b| b.to_vec()).unwrap_or_default());
    } else if v.is_array() {
        w.value(7u8);
        let a = v.read_lock::<Array>().map(|a| a.to_vec()).unwrap_or_default();
        w.value(a.len() as u64);
        a.iter().for_each(|x| save(w, x));
    } else if v.is_map() {
        w.value(8u8);
        save_map(w, &v.read_lock::<Map>().map(|m| m.clone()).unwrap_or_default());
    } else {
        w.value(0u8); // unit (and what `unsavable` has refused already)
    }
}

pub fn save_map(w: &mut StateWriter, m: &Map) {
    w.value(m.len() as u64);
    for (k, v) in m {
        w.text(k);
        save(w, v);
    }
}

fn restore_at(r: &mut StateReader, depth: usize) -> StateResult<Dynamic> {
    if depth > MAX_DEPTH {
        return Err(format!("script values nested deeper than {MAX_DEPTH}"));
    }
    Ok(match r.value::<u8>()? {
        0 => Dynamic::UNIT,
        1 => Dynamic::from_bool(r.value()?),
        2 => Dynamic::from_int(r.value()?),
        3 => Dynamic::from_float(r.value()?),
        4 => Dynamic::from_char(char::from_u32(r.value()?).ok_or("a character that is not one")?),
        5 => Dynamic::from(r.text()?),
        6 => Dynamic::from_blob(r.values()?),
        7 => {
            let n = count(r)?;
            let mut a = Array::new();
            for _ in 0..n {
                a.push(restore_at(r, depth + 1)?);
            }
            Dynamic::from_array(a)
        }
        8 => Dynamic::from_map(restore_map_at(r, depth + 1)?),
        k => return Err(format!("a script value of unknown kind {k}")),
    })
}

pub fn restore_map(r: &mut StateReader) -> StateResult<Map> {
    restore_map_at(r, 0)
}

fn restore_map_at(r: &mut StateReader, depth: usize) -> StateResult<Map> {
    let n = count(r)?;
    let mut m = Map::new();
    for _ in 0..n {
        let k = r.text()?;
        m.insert(k.into(), restore_at(r, depth)?);
    }
    Ok(m)
}

/// An element count (each element then reads at least a byte, so a
/// count past the file's end fails there, before it allocates much).
fn count(r: &mut StateReader) -> StateResult<u64> {
    let n = r.value::<u64>()?;
    if n > 1 << 40 {
        return Err(format!("a list of {n} script values"));
    }
    Ok(n)
}
