//! A run's histories read back from its `histories.csv` (or handed over
//! in memory by a script's run value).

use std::path::Path;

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
    /// Reads `histories.csv` in a run's output folder (or the file itself).
    pub fn read(path: &Path) -> Result<Self, String> {
        let file = if path.is_dir() { path.join("histories.csv") } else { path.to_path_buf() };
        let size = std::fs::metadata(&file).map_err(|e| format!("cannot read {}: {e}", file.display()))?.len();
        if size > MAX_BYTES {
            return Err(format!("{} is {size} bytes, over the limit of {MAX_BYTES}", file.display()));
        }
        let text = std::fs::read_to_string(&file).map_err(|e| format!("cannot read {}: {e}", file.display()))?;
        Self::parse(&text).map_err(|m| format!("{}: {m}", file.display()))
    }

    pub fn parse(text: &str) -> Result<Self, String> {
        let mut lines = text.lines();
        let header = lines.next().ok_or("empty file")?;
        let mut names: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
        if names.first().map(String::as_str) != Some("t") {
            return Err("line 1: a histories file starts with the column `t`".into());
        }
        names.remove(0);
        let mut t = Vec::new();
        let mut cols = vec![Vec::new(); names.len()];
        for (i, line) in lines.enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            let mut fields = line.split(',');
            let time = fields.next().and_then(|f| f.trim().parse::<f64>().ok()).ok_or_else(|| format!("line {}: no time", i + 2))?;
            t.push(time);
            for col in cols.iter_mut() {
                let f = fields.next().ok_or_else(|| format!("line {}: fewer columns than the header", i + 2))?.trim();
                col.push(if f.is_empty() {
                    f64::NAN
                } else {
                    f.parse::<f64>().map_err(|_| format!("line {}: `{f}` is not a number", i + 2))?
                });
            }
        }
        Ok(Histories { t, names, cols })
    }

    pub fn column(&self, name: &str) -> Result<&[f64], String> {
        match self.names.iter().position(|n| n == name) {
            Some(k) => Ok(&self.cols[k]),
            None => {
                let hint = crate::lang::diag::closest(name, self.names.iter().map(String::as_str))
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
        if let Some(w) = t.windows(2).find(|w| ((w[1] - w[0]) - dt).abs() > 1e-6 * dt) {
            return Err(format!(
                "`{name}` is not recorded at a uniform interval (a step of {:e} s against the mean {dt:e} s)",
                w[1] - w[0]
            ));
        }
        Ok((dt, v))
    }
}
