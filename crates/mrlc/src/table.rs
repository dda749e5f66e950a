//! The one CSV writer: rows are serde structs, the header is their field
//! names, and a column whose name depends on the run (the swept key) is
//! renamed in the header only.

use anyhow::{Context, Result};
use serde::Serialize;
use std::path::Path;

/// Writes `rows` to `path` as CSV, the header from the field names with
/// each `(field, column)` of `renames` renamed. No rows: an empty file.
pub fn write_csv<T: Serialize>(path: &Path, rows: &[T], renames: &[(&str, &str)]) -> Result<()> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for row in rows {
        w.serialize(row)?;
    }
    let bytes = w.into_inner().map_err(|e| e.into_error())?;
    let text = String::from_utf8(bytes).context("CSV is UTF-8")?;
    let text = match text.split_once('\n') {
        Some((header, body)) => {
            let header: Vec<&str> = header
                .split(',')
                .map(|name| {
                    renames
                        .iter()
                        .find(|(field, _)| *field == name)
                        .map_or(name, |(_, column)| column)
                })
                .collect();
            format!("{}\n{body}", header.join(","))
        }
        None => text,
    };
    std::fs::write(path, text).with_context(|| format!("cannot write {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Serialize)]
    struct Row {
        parameter_value: f64,
        amplitude_rad: Option<f64>,
    }

    #[test]
    fn the_swept_column_is_renamed_in_the_header_only() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.csv");
        let rows = [
            Row {
                parameter_value: 0.5,
                amplitude_rad: Some(2.0),
            },
            Row {
                parameter_value: 0.25,
                amplitude_rad: None,
            },
        ];
        write_csv(&path, &rows, &[("parameter_value", "kp_a_per_rad")]).unwrap();
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            "kp_a_per_rad,amplitude_rad\n0.5,2.0\n0.25,\n"
        );
    }
}
