//! The long tables as CSV (one file per table, metadata as `# key: value`
//! comment lines at the top) and as one JSON object.

use super::tables::{Cell, Table};
use serde_json::Value;
use std::io::Write;

/// A CSV field: as it is, or in double quotes (doubled inside) when it
/// holds a comma, quote or line break (RFC 4180). Hand-written: the only
/// quoting these tables need, not worth a CSV crate.
fn csv_field(s: &str) -> std::borrow::Cow<'_, str> {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\"")).into()
    } else {
        s.into()
    }
}

/// Writes `table` as CSV: the `metadata` lines (`# key: value`, read past
/// with `pandas.read_csv(f, comment='#')`), `# table: NAME`, the header
/// row and one row per table row. Numbers in Rust's shortest round-trip
/// form; a value that is not finite as `NaN`, `inf` or `-inf`.
pub fn write_csv(
    w: &mut dyn Write,
    table: &Table<'_>,
    metadata: &[(String, String)],
) -> std::io::Result<()> {
    for (k, v) in metadata {
        writeln!(w, "# {k}: {}", v.replace(['\n', '\r'], " "))?;
    }
    writeln!(w, "# table: {}", table.name)?;
    let header: Vec<_> = table.columns.iter().map(|(c, _)| csv_field(c)).collect();
    writeln!(w, "{}", header.join(","))?;
    let mut cells = Vec::with_capacity(table.columns.len());
    for i in 0..table.rows {
        table.row(i, &mut cells);
        for (c, cell) in cells.iter().enumerate() {
            if c > 0 {
                w.write_all(b",")?;
            }
            match cell {
                Cell::F(v) => write!(w, "{v}")?,
                Cell::I(v) => write!(w, "{v}")?,
                Cell::S(s) => w.write_all(csv_field(s).as_bytes())?,
            }
        }
        w.write_all(b"\n")?;
    }
    Ok(())
}

/// Writes one JSON object `{"metadata": {...}, "muscles": [...],
/// "regions": [...], "steps": [...]}`: each table as an array of records
/// (objects keyed by column name). A value that is not finite is `null`.
pub fn write_json(
    w: &mut dyn Write,
    tables: &[Table<'_>],
    metadata: &Value,
) -> std::io::Result<()> {
    w.write_all(b"{\"metadata\":")?;
    serde_json::to_writer(&mut *w, metadata).map_err(std::io::Error::other)?;
    let mut cells = Vec::new();
    for table in tables {
        // Keys once, escaped by serde_json.
        let keys: Vec<String> = table
            .columns
            .iter()
            .map(|(c, _)| serde_json::to_string(c).map_err(std::io::Error::other))
            .collect::<Result<_, _>>()?;
        write!(w, ",\n\"{}\":[", table.name)?;
        for i in 0..table.rows {
            table.row(i, &mut cells);
            w.write_all(if i == 0 { b"\n{" } else { b",\n{" })?;
            for (c, cell) in cells.iter().enumerate() {
                if c > 0 {
                    w.write_all(b",")?;
                }
                w.write_all(keys[c].as_bytes())?;
                w.write_all(b":")?;
                match cell {
                    Cell::F(v) if v.is_finite() => {
                        serde_json::to_writer(&mut *w, v).map_err(std::io::Error::other)?
                    }
                    Cell::F(_) => w.write_all(b"null")?,
                    Cell::I(v) => write!(w, "{v}")?,
                    Cell::S(s) => {
                        serde_json::to_writer(&mut *w, s).map_err(std::io::Error::other)?
                    }
                }
            }
            w.write_all(b"}")?;
        }
        w.write_all(b"]")?;
    }
    w.write_all(b"}\n")
}
