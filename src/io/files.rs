//! Reading input files safely: only regular files (a FIFO would block, a
//! device never ends), at most a given size (`/dev/zero` would fill memory),
//! and, for scenes that a script runs, only below the folders the script
//! may read, judged by the real path with every symlink resolved.

use std::io::Read;
use std::path::{Component, Path, PathBuf};

/// Which files may be read.
#[derive(Clone, Debug, Default)]
pub struct ReadAccess {
    /// `None`: any file the user can read (a scene given on the command
    /// line). `Some`: only below these folders, as real paths.
    roots: Option<Vec<PathBuf>>,
}

impl ReadAccess {
    pub fn anywhere() -> Self {
        ReadAccess { roots: None }
    }

    /// Only files whose real path lies below one of `roots`.
    pub fn below(roots: &[PathBuf]) -> Self {
        let mut real: Vec<PathBuf> = Vec::new();
        for r in roots.iter().map(|r| real_path(r)) {
            if !real.contains(&r) {
                real.push(r);
            }
        }
        ReadAccess { roots: Some(real) }
    }

    pub fn is_confined(&self) -> bool {
        self.roots.is_some()
    }

    /// The real path of `path` if it may be read: it must exist, be a
    /// regular file, and (when confined) lie below a root. The error is
    /// the reason, for the caller to put after the path.
    pub fn check(&self, path: &Path) -> Result<PathBuf, String> {
        let real = match std::fs::canonicalize(path) {
            Ok(real) => real,
            // A missing file outside the roots is refused as outside, so
            // that a script cannot probe what exists there.
            Err(_) if self.roots.is_some() => real_path(path),
            Err(e) => return Err(e.to_string()),
        };
        if let Some(roots) = &self.roots {
            if !roots.iter().any(|r| real.starts_with(r)) {
                let shown: Vec<String> = roots.iter().map(|r| r.display().to_string()).collect();
                return Err(format!(
                    "it is outside the folders a script may read ({}){}",
                    shown.join(", "),
                    if real != normalise(path) { format!("; it leads to {}", real.display()) } else { String::new() }
                ));
            }
        }
        let meta = std::fs::metadata(&real).map_err(|e| e.to_string())?;
        // (For a confined read of a missing file inside the roots, this is
        // where its "No such file" comes from.)
        if !meta.is_file() {
            return Err("it is not a regular file".into());
        }
        Ok(real)
    }

    /// The file's bytes, refused past `cap` bytes; the error is the reason.
    pub fn read(&self, path: &Path, cap: u64) -> Result<Vec<u8>, String> {
        read_capped(&self.check(path)?, cap)
    }
}

/// At most `cap` bytes of a file; a longer file is an error naming the cap.
/// The memory for the file's size is asked for before anything is read, and
/// a machine that cannot give it is an error, not an abort (a sparse file
/// of a terabyte is a regular file).
pub fn read_capped(path: &Path, cap: u64) -> Result<Vec<u8>, String> {
    let file = std::fs::File::open(path).map_err(|e| e.to_string())?;
    let size = file.metadata().map_err(|e| e.to_string())?.len();
    if size > cap {
        return Err(format!("it is larger than {} (the most this reads)", bytes_text(cap)));
    }
    let mut out = Vec::new();
    // One byte more, so that a file that grew since is seen to be too long.
    out.try_reserve_exact(size as usize + 1)
        .map_err(|_| format!("it is {} and this machine cannot hold that in memory", bytes_text(size)))?;
    file.take(cap + 1).read_to_end(&mut out).map_err(|e| e.to_string())?;
    if out.len() as u64 > cap {
        return Err(format!("it is larger than {} (the most this reads)", bytes_text(cap)));
    }
    Ok(out)
}

/// `4 MiB`, `256 MiB`, `512 KiB`.
pub fn bytes_text(n: u64) -> String {
    match n {
        n if n >= 1 << 30 && n % (1 << 30) == 0 => format!("{} GiB", n >> 30),
        n if n >= 1 << 20 && n % (1 << 20) == 0 => format!("{} MiB", n >> 20),
        n if n >= 1 << 10 && n % (1 << 10) == 0 => format!("{} KiB", n >> 10),
        n => format!("{n} bytes"),
    }
}

/// An estimate of bytes in decimal units, three digits: `2.93 GB`, `812 kB`.
pub fn bytes_rounded(n: f64) -> String {
    const UNITS: [&str; 6] = ["B", "kB", "MB", "GB", "TB", "PB"];
    let mut v = n;
    let mut k = 0;
    while v >= 999.5 && k + 1 < UNITS.len() {
        v /= 1000.0;
        k += 1;
    }
    match (k, v) {
        (0, _) => format!("{v:.0} B"),
        (_, v) if v < 9.995 => format!("{v:.2} {}", UNITS[k]),
        (_, v) if v < 99.95 => format!("{v:.1} {}", UNITS[k]),
        _ => format!("{v:.0} {}", UNITS[k]),
    }
}

/// A size as a user writes it: `500MB`, `16 GiB`, `1.5TB`, `2000000` (bytes).
pub fn parse_bytes(text: &str) -> Result<u64, String> {
    let t = text.trim();
    let split = t.trim_end_matches(|c: char| c.is_ascii_alphabetic()).len();
    let (number, unit) = (t[..split].trim(), t[split..].trim());
    let scale: f64 = match unit {
        "" | "B" => 1.0,
        "kB" | "KB" => 1e3,
        "MB" => 1e6,
        "GB" => 1e9,
        "TB" => 1e12,
        "KiB" => 1024.0,
        "MiB" => 1024.0 * 1024.0,
        "GiB" => 1024.0 * 1024.0 * 1024.0,
        "TiB" => 1024.0 * 1024.0 * 1024.0 * 1024.0,
        _ => return Err(format!("`{unit}` is not a unit of size here (B, kB, MB, GB, TB, KiB, MiB, GiB, TiB)")),
    };
    let v: f64 = number.parse().map_err(|_| format!("`{number}` is not a number"))?;
    let bytes = v * scale;
    if !(bytes.is_finite() && bytes >= 1.0 && bytes < 1e18) {
        return Err(format!("`{text}` is not a size from 1 B to 1e18 B"));
    }
    Ok(bytes as u64)
}

/// Bytes as text, or where the first invalid UTF-8 byte is.
pub fn utf8(bytes: Vec<u8>) -> Result<String, Utf8Error> {
    String::from_utf8(bytes).map_err(|e| {
        let offset = e.utf8_error().valid_up_to();
        let bytes = e.into_bytes();
        Utf8Error { byte: bytes[offset], offset, lossy: String::from_utf8_lossy(&bytes).into_owned() }
    })
}

/// Text that is not UTF-8: the first bad byte, its offset, and the text
/// with bad bytes replaced (the same up to `offset`, so the offset can be
/// shown as a line and column in it).
#[derive(Debug)]
pub struct Utf8Error {
    pub byte: u8,
    pub offset: usize,
    pub lossy: String,
}

/// Lexically normalised absolute path (no file-system access, so it works
/// for files that do not exist yet).
pub fn normalise(p: &Path) -> PathBuf {
    let abs = if p.is_absolute() { p.to_path_buf() } else { std::env::current_dir().unwrap_or_default().join(p) };
    let mut out = PathBuf::new();
    for c in abs.components() {
        match c {
            Component::ParentDir => {
                out.pop();
            }
            Component::CurDir => {}
            other => out.push(other.as_os_str()),
        }
    }
    out
}

/// The real path of `p`, also for a path that does not exist yet: its
/// longest existing ancestor resolved (symlinks followed), the rest as
/// written.
pub fn real_path(p: &Path) -> PathBuf {
    let p = normalise(p);
    let mut existing = p.as_path();
    let mut rest = Vec::new();
    loop {
        if let Ok(real) = std::fs::canonicalize(existing) {
            let mut out = real;
            for c in rest.iter().rev() {
                out.push(c);
            }
            return out;
        }
        match (existing.parent(), existing.file_name()) {
            (Some(parent), Some(name)) => {
                rest.push(name.to_os_string());
                existing = parent;
            }
            _ => return p,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_are_capped_and_confined() {
        let dir = std::env::temp_dir().join(format!("demwave-files-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("inside")).unwrap();
        std::fs::write(dir.join("inside/a.txt"), "hello").unwrap();
        std::fs::write(dir.join("secret.txt"), "no").unwrap();
        let access = ReadAccess::below(&[dir.join("inside")]);
        assert_eq!(access.read(&dir.join("inside/a.txt"), 100).unwrap(), b"hello");
        assert!(access.read(&dir.join("inside/../secret.txt"), 100).unwrap_err().contains("outside"));
        #[cfg(unix)]
        {
            std::os::unix::fs::symlink(dir.join("secret.txt"), dir.join("inside/link.txt")).unwrap();
            let e = access.read(&dir.join("inside/link.txt"), 100).unwrap_err();
            assert!(e.contains("outside") && e.contains("leads to"), "{e}");
            assert!(ReadAccess::anywhere().read(Path::new("/dev/zero"), 100).unwrap_err().contains("not a regular file"));
        }
        assert!(ReadAccess::anywhere().read(&dir.join("inside/a.txt"), 3).unwrap_err().contains("larger than 3 bytes"));
        assert!(ReadAccess::anywhere().read(&dir.join("inside"), 3).unwrap_err().contains("not a regular file"));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn sizes_parse_and_print() {
        assert_eq!(parse_bytes("500MB"), Ok(500_000_000));
        assert_eq!(parse_bytes("16 GiB"), Ok(16 << 30));
        assert_eq!(parse_bytes("1e3kB"), Ok(1_000_000));
        assert_eq!(parse_bytes("42"), Ok(42));
        assert!(parse_bytes("5 parsecs").unwrap_err().contains("not a unit of size"));
        assert!(parse_bytes("-5GB").unwrap_err().contains("not a size"));
        assert_eq!(bytes_rounded(2.93e9), "2.93 GB");
        assert_eq!(bytes_rounded(812.0), "812 B");
        assert_eq!(bytes_rounded(1e6), "1.00 MB");
        assert_eq!(bytes_rounded(8.12e14), "812 TB");
        assert_eq!(bytes_rounded(45.6e3), "45.6 kB");
    }

    #[test]
    fn invalid_utf8_is_located() {
        let e = utf8(b"ab\n\xffc".to_vec()).unwrap_err();
        assert_eq!((e.byte, e.offset), (0xff, 3));
        assert!(e.lossy.starts_with("ab\n"));
    }
}
