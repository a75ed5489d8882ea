//! A run's histories read back from its `histories.csv` (or handed over
//! in memory by a script's run value).

use std::path::Path;

use crate::io::files::ReadAccess;

/// Histories: the row times and one column per monitor quantity (NaN
/// where a row does not record it).
pub struct Histories {
    pub t: Vec<f64>,
    pub names: Vec<String>,
    pub cols: Vec<Vec<f64>>,
}

/// Largest histories file read (the run's own limit on histories is 4 GiB
/// in memory; its CSV is about twice as long).
const MAX_BYTES: u64 = 16 << 30;

impl Histories {
    /// A run's histories as its recorder holds them (every column).
    pub fn recorded(rec: &crate::io::record::Recorder) -> Histories {
        Histories { t: rec.t.clone(), names: rec.names.clone(), cols: rec.cols.clone() }
    }

    /// Reads `histories.csv` in a run's output folder (or the file itself):
    /// a regular file only (a FIFO would block, a device never end), at
    /// most [`MAX_BYTES`].
    pub fn read(path: &Path) -> Result<Self, PostError> {
        let file = file_of(path);
        let bytes = ReadAccess::anywhere().read(&file, MAX_BYTES).map_err(|e| format!("cannot read {}: {e}", file.display()))?;
        let text = crate::io::files::utf8(bytes).map_err(|e| {
            let (line, col) = crate::diag::line_col(&e.lossy, e.offset);
            PostError::At(format!("{}:{line}:{col}: byte 0x{:02x} is not UTF-8 text", file.display(), e.byte))
        })?;
        Self::parse(&text).map_err(|m| PostError::At(format!("{}:{m}", file.display())))
    }

    /// The histories in `text` (read by the `csv` crate); an error is
    /// `LINE:COL: what is wrong`.
    pub fn parse(text: &str) -> Result<Self, String> {
        let mut reader = csv::ReaderBuilder::new().has_headers(false).flexible(true).from_reader(text.as_bytes());
        let mut records = reader.records();
        let header = match records.next() {
            Some(Ok(h)) => h,
            Some(Err(e)) => return Err(csv_error(&e)),
            None => return Err("1:1: the file is empty; a histories file starts with the header `t,...`".into()),
        };
        let mut names: Vec<String> = header.iter().map(|s| s.trim().to_string()).collect();
        if names.first().map(String::as_str) != Some("t") {
            return Err(format!("1:1: a histories file starts with the column `t`, not `{}`", shown(names.first().map_or("", |n| n))));
        }
        names.remove(0);
        let mut t: Vec<f64> = Vec::new();
        let mut cols = vec![Vec::new(); names.len()];
        for record in records {
            let record = record.map_err(|e| csv_error(&e))?;
            let row = record.position().map_or(0, |p| p.line());
            if record.len() == 1 && record[0].trim().is_empty() {
                continue;
            }
            if record.len() != names.len() + 1 {
                return Err(format!(
                    "{row}:1: this row has {} fields, the header {} (`t` and {} histories)",
                    record.len(),
                    names.len() + 1,
                    names.len()
                ));
            }
            let col_of = |k: usize| 1 + record.range(k).map_or(0, |r| r.start);
            let time_text = record[0].trim();
            let time = time_text.parse::<f64>().map_err(|_| format!("{row}:1: the time `{}` is not a number", shown(time_text)))?;
            if !time.is_finite() {
                return Err(format!("{row}:1: the time `{}` is not finite", shown(time_text)));
            }
            if let Some(&last) = t.last() {
                if time <= last {
                    return Err(format!("{row}:1: the time {time:e} s does not follow the row before's {last:e} s (times must increase)"));
                }
            }
            t.push(time);
            for (k, col) in cols.iter_mut().enumerate() {
                let f = record[k + 1].trim();
                col.push(if f.is_empty() {
                    f64::NAN
                } else {
                    f.parse::<f64>().map_err(|_| format!("{row}:{}: `{}` is not a number", col_of(k + 1), shown(f)))?
                });
            }
        }
        Ok(Histories { t, names, cols })
    }

    pub fn column(&self, name: &str) -> Result<&[f64], String> {
        match self.names.iter().position(|n| n == name) {
            Some(k) => Ok(&self.cols[k]),
            None => {
                let hint = crate::diag::closest(name, self.names.iter().map(String::as_str))
                    .map(|c| format!("; did you mean `{c}`?"))
                    .unwrap_or_default();
                Err(format!("no history `{name}` (the run records {}){hint}", self.names.join(", ")))
            }
        }
    }

    /// The recorded samples of `name` and their interval, checked uniform
    /// (a monitor records every `every` steps of a fixed time step).
    pub fn uniform(&self, name: &str) -> Result<(f64, Vec<f64>), String> {
        let col = self.column(name)?;
        let (t, v): (Vec<f64>, Vec<f64>) = self.t.iter().zip(col).filter(|(_, v)| v.is_finite()).map(|(t, v)| (*t, *v)).unzip();
        if v.len() < 8 {
            return Err(format!("`{name}` has {} recorded samples; a spectrum needs at least 8", v.len()));
        }
        let dt = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(format!("`{name}` has no positive sample interval (its times span {:e} s)", t[t.len() - 1] - t[0]));
        }
        if let Some(w) = t.windows(2).find(|w| ((w[1] - w[0]) - dt).abs() > 1e-6 * dt) {
            return Err(format!(
                "`{name}` is not recorded at a uniform interval (a step of {:e} s against the mean {dt:e} s)",
                w[1] - w[0]
            ));
        }
        Ok((dt, v))
    }
}

/// What went wrong in a post-processing command: at a place in a file
/// (`histories.csv:3:1: ...`, shown as it is) or not (shown after `error: `).
#[derive(Debug, PartialEq)]
pub enum PostError {
    At(String),
    Plain(String),
}

impl From<String> for PostError {
    fn from(m: String) -> Self {
        PostError::Plain(m)
    }
}

impl From<&str> for PostError {
    fn from(m: &str) -> Self {
        PostError::Plain(m.to_string())
    }
}

impl std::fmt::Display for PostError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PostError::At(m) => write!(f, "{m}"),
            PostError::Plain(m) => write!(f, "error: {m}"),
        }
    }
}

/// The histories file of a run's output folder (or the file itself).
pub fn file_of(path: &Path) -> std::path::PathBuf {
    if path.is_dir() {
        path.join("histories.csv")
    } else {
        path.to_path_buf()
    }
}

/// A CSV syntax error at its line.
fn csv_error(e: &csv::Error) -> String {
    let line = e.position().map_or(1, |p| p.line());
    format!("{line}:1: {e}")
}

/// A field as an error shows it: at most 40 characters of it.
fn shown(text: &str) -> String {
    crate::text::shorten(text, 40)
}
