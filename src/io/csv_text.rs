//! Every CSV demwave writes goes through the `csv` crate: a field holding
//! a comma, a quote or a line break is quoted (RFC 4180), so Python's
//! `csv`, pandas and the `csv` crate read each row with as many fields as
//! its header. Lines end in `\n`.

use std::io::Write;

fn writer<W: Write>(out: W) -> csv::Writer<W> {
    csv::WriterBuilder::new().terminator(csv::Terminator::Any(b'\n')).from_writer(out)
}

/// A whole table: the header, then the rows (each as many fields as the
/// header; a row of another length is an error, not a ragged file).
pub fn table<H: AsRef<str>>(header: &[H], rows: impl IntoIterator<Item = Vec<String>>) -> Result<String, String> {
    let mut w = writer(Vec::new());
    w.write_record(header.iter().map(|h| h.as_ref())).map_err(|e| e.to_string())?;
    for (k, row) in rows.into_iter().enumerate() {
        if row.len() != header.len() {
            return Err(format!("row {} has {} fields, the header {}", k + 1, row.len(), header.len()));
        }
        w.write_record(&row).map_err(|e| e.to_string())?;
    }
    let bytes = w.into_inner().map_err(|e| e.to_string())?;
    String::from_utf8(bytes).map_err(|e| e.to_string())
}

/// A history value as `histories.csv` holds it: ten significant digits,
/// empty where the row does not record it (not finite).
pub fn history_value(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.9e}")
    } else {
        String::new()
    }
}

/// `histories.csv`'s header: `t` and the columns' names.
pub fn write_histories_header(out: &mut impl Write, names: &[String]) -> std::io::Result<()> {
    let mut w = writer(out);
    w.write_record(std::iter::once("t").chain(names.iter().map(String::as_str)))?;
    w.flush()
}

/// Rows `rows` of the histories (`t` and the columns) in `histories.csv`'s form.
pub fn write_histories_rows(out: &mut impl Write, t: &[f64], cols: &[Vec<f64>], rows: std::ops::Range<usize>) -> std::io::Result<()> {
    let mut w = writer(out);
    let mut record = csv::StringRecord::new();
    for row in rows {
        record.clear();
        record.push_field(&history_value(t[row]));
        for c in cols {
            record.push_field(&history_value(c[row]));
        }
        w.write_record(&record)?;
    }
    w.flush()
}

#[cfg(test)]
mod tests {
    #[test]
    fn fields_that_need_quotes_get_them_and_rows_keep_their_length() {
        let text = super::table(&["label", "x"], [vec!["a, b".to_string(), "1".into()], vec!["say \"hi\"".into(), "2".into()]]).unwrap();
        assert_eq!(text, "label,x\n\"a, b\",1\n\"say \"\"hi\"\"\",2\n");
        assert!(super::table(&["a", "b"], [vec!["1".to_string()]]).unwrap_err().contains("row 1 has 1 fields, the header 2"));
        let mut out = Vec::new();
        super::write_histories_header(&mut out, &["P1.vx".into(), "P2.ux".into()]).unwrap();
        super::write_histories_rows(&mut out, &[0.0, 1e-3], &[vec![1.5, f64::NAN], vec![-2.0, 3.0]], 0..2).unwrap();
        assert_eq!(
            String::from_utf8(out).unwrap(),
            "t,P1.vx,P2.ux\n0.000000000e0,1.500000000e0,-2.000000000e0\n1.000000000e-3,,3.000000000e0\n"
        );
    }
}
