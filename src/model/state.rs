//! The bytes of a checkpoint: plain numbers and arrays, little-endian,
//! in named sections, so that a run's state can be written between two
//! steps and read back into a model built again from the same scene.
//!
//! A reader trusts nothing: every length is checked against the bytes
//! that are left before anything is allocated, every section's name
//! against the one expected, and a restored array's length against the
//! one the rebuilt model has, so a truncated, corrupt or foreign file
//! ends in a message, never a panic or a runaway allocation.

/// A value of fixed size with an exact byte form (bits, not decimals:
/// a resumed run must see the very same numbers).
pub trait Plain: Copy + Default {
    const SIZE: usize;
    fn put(self, out: &mut Vec<u8>);
    fn get(bytes: &[u8]) -> Self;
}

macro_rules! plain_number {
    ($($t:ty),*) => {$(
        impl Plain for $t {
            const SIZE: usize = std::mem::size_of::<$t>();
            fn put(self, out: &mut Vec<u8>) {
                out.extend_from_slice(&self.to_le_bytes());
            }
            fn get(bytes: &[u8]) -> Self {
                <$t>::from_le_bytes(bytes[..Self::SIZE].try_into().expect("SIZE bytes"))
            }
        }
    )*};
}
plain_number!(f64, u64, i64, u32, u16, u8);

impl Plain for bool {
    const SIZE: usize = 1;
    fn put(self, out: &mut Vec<u8>) {
        out.push(self as u8);
    }
    fn get(bytes: &[u8]) -> Self {
        bytes[0] != 0
    }
}

impl<T: Plain, const N: usize> Plain for [T; N]
where
    [T; N]: Default,
{
    const SIZE: usize = T::SIZE * N;
    fn put(self, out: &mut Vec<u8>) {
        for v in self {
            v.put(out);
        }
    }
    fn get(bytes: &[u8]) -> Self {
        let mut a = <[T; N]>::default();
        for (k, v) in a.iter_mut().enumerate() {
            *v = T::get(&bytes[k * T::SIZE..]);
        }
        a
    }
}

#[derive(Default)]
pub struct StateWriter {
    pub bytes: Vec<u8>,
    /// Why the state cannot be saved, if some part of it cannot (the
    /// checkpoint is then not written, and says why).
    pub refused: Option<String>,
}

impl StateWriter {
    pub fn new() -> Self {
        Self::default()
    }
    /// Starts a section: its name is checked on reading, so a stage that
    /// reads more or less than it wrote is caught at the next section.
    pub fn section(&mut self, name: &str) {
        self.text(name);
    }
    pub fn value<T: Plain>(&mut self, v: T) {
        v.put(&mut self.bytes);
    }
    pub fn values<T: Plain>(&mut self, v: &[T]) {
        self.value(v.len() as u64);
        self.bytes.reserve(v.len() * T::SIZE);
        for &x in v {
            x.put(&mut self.bytes);
        }
    }
    pub fn text(&mut self, s: &str) {
        self.values(s.as_bytes());
    }
    /// Marks the state as one that cannot be saved (the first reason kept).
    pub fn refuse(&mut self, why: String) {
        self.refused.get_or_insert(why);
    }
}

pub struct StateReader<'a> {
    bytes: &'a [u8],
    at: usize,
}

pub type StateResult<T> = Result<T, String>;

impl<'a> StateReader<'a> {
    pub fn new(bytes: &'a [u8]) -> Self {
        StateReader { bytes, at: 0 }
    }
    pub fn remaining(&self) -> usize {
        self.bytes.len() - self.at
    }
    pub fn is_done(&self) -> bool {
        self.at == self.bytes.len()
    }
    fn take(&mut self, n: usize) -> StateResult<&'a [u8]> {
        if self.bytes.len() - self.at < n {
            return Err(format!("it ends early (at byte {} of {}, {n} more expected)", self.at, self.bytes.len()));
        }
        let s = &self.bytes[self.at..self.at + n];
        self.at += n;
        Ok(s)
    }
    pub fn section(&mut self, name: &str) -> StateResult<()> {
        let found = self.text().map_err(|e| format!("section `{name}`: {e}"))?;
        if found != name {
            return Err(format!("section `{name}` expected, `{found}` found"));
        }
        Ok(())
    }
    pub fn value<T: Plain>(&mut self) -> StateResult<T> {
        Ok(T::get(self.take(T::SIZE)?))
    }
    pub fn values<T: Plain>(&mut self) -> StateResult<Vec<T>> {
        let n = self.value::<u64>()?;
        let left = (self.bytes.len() - self.at) / T::SIZE.max(1);
        if n > left as u64 {
            return Err(format!("an array of {n} values, with room for {left} left"));
        }
        let raw = self.take(n as usize * T::SIZE)?;
        Ok(raw.chunks_exact(T::SIZE).map(T::get).collect())
    }
    /// An array that must have `len` values (the rebuilt model's count).
    pub fn values_of<T: Plain>(&mut self, len: usize, what: &str) -> StateResult<Vec<T>> {
        let v = self.values()?;
        if v.len() != len {
            return Err(format!("{what}: {} values saved, the model has {len}", v.len()));
        }
        Ok(v)
    }
    /// Reads into `into` an array of the length it has.
    pub fn fill<T: Plain>(&mut self, into: &mut Vec<T>, what: &str) -> StateResult<()> {
        *into = self.values_of(into.len(), what)?;
        Ok(())
    }
    pub fn text(&mut self) -> StateResult<String> {
        let raw = self.values::<u8>()?;
        String::from_utf8(raw).map_err(|_| "a text that is not UTF-8".to_string())
    }
}

/// FNV-1a, 64 bits: a checksum of a checkpoint's bytes and a fingerprint
/// of a model (not cryptographic: it finds accidents, not attacks).
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_hostile_lengths() {
        let mut w = StateWriter::new();
        w.section("a");
        w.value(1.5f64);
        w.values(&[[1.0f64, -0.0], [f64::MIN_POSITIVE, 3.0]]);
        w.values(&[true, false]);
        w.text("né");
        let mut r = StateReader::new(&w.bytes);
        r.section("a").unwrap();
        assert_eq!(r.value::<f64>().unwrap(), 1.5);
        let v: Vec<[f64; 2]> = r.values().unwrap();
        assert_eq!(v[0][1].to_bits(), (-0.0f64).to_bits());
        assert_eq!(v[1][0], f64::MIN_POSITIVE);
        assert_eq!(r.values::<bool>().unwrap(), vec![true, false]);
        assert_eq!(r.text().unwrap(), "né");
        assert!(r.is_done());
        // A length past the end is refused before any allocation.
        let mut bad = Vec::new();
        u64::MAX.put(&mut bad);
        assert!(StateReader::new(&bad).values::<f64>().unwrap_err().contains("room for 0"));
        assert!(StateReader::new(&w.bytes).section("b").unwrap_err().contains("`a` found"));
        assert!(StateReader::new(&w.bytes[..3]).section("a").is_err());
    }
}
