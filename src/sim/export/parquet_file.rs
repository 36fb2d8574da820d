//! The long tables as Parquet files through the `parquet` crate's typed
//! column writers (no Arrow): DOUBLE for reals, INT64 for `step` and
//! `iterations`, BYTE_ARRAY with the STRING logical type for names, all
//! REQUIRED, Snappy-compressed, in row groups of up to [`ROW_GROUP_ROWS`]
//! rows. The metadata goes into the file's key-value metadata: each
//! flattened key (`model.sha256`, `protocol.duration_s`, ...), `table`, and
//! `metadata_json` holding the whole object as JSON.

use super::tables::{Cell, Kind, Table};
use parquet::basic::{Compression, LogicalType, Repetition, Type as PhysicalType};
use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::errors::ParquetError;
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;
use std::io::Write;
use std::sync::Arc;

/// Rows per row group (bounds the memory a write takes: one group's
/// columns at a time).
pub const ROW_GROUP_ROWS: usize = 65_536;

fn io(e: ParquetError) -> std::io::Error {
    std::io::Error::other(format!("parquet: {e}"))
}

fn schema(table: &Table<'_>) -> Result<Type, ParquetError> {
    let fields = table
        .columns
        .iter()
        .map(|(name, kind)| {
            let (physical, logical) = match kind {
                Kind::F64 => (PhysicalType::DOUBLE, None),
                Kind::I64 => (PhysicalType::INT64, None),
                Kind::Str => (PhysicalType::BYTE_ARRAY, Some(LogicalType::String)),
            };
            Type::primitive_type_builder(name, physical)
                .with_repetition(Repetition::REQUIRED)
                .with_logical_type(logical)
                .build()
                .map(Arc::new)
        })
        .collect::<Result<Vec<_>, _>>()?;
    Type::group_type_builder(table.name)
        .with_fields(fields)
        .build()
}

/// Writes `table` as a Parquet file with `metadata` (flattened pairs) and
/// `metadata_json` in its key-value metadata.
pub fn write_parquet(
    w: &mut (dyn Write + Send),
    table: &Table<'_>,
    metadata: &[(String, String)],
    metadata_json: &str,
) -> std::io::Result<()> {
    let mut kv: Vec<KeyValue> = metadata
        .iter()
        .map(|(k, v)| KeyValue::new(k.clone(), v.clone()))
        .collect();
    kv.push(KeyValue::new("table".into(), table.name.to_string()));
    kv.push(KeyValue::new(
        "metadata_json".into(),
        metadata_json.to_string(),
    ));
    let props = WriterProperties::builder()
        .set_compression(Compression::SNAPPY)
        .set_key_value_metadata(Some(kv))
        .set_created_by(format!("myofatigue {}", env!("CARGO_PKG_VERSION")))
        .build();
    let schema = Arc::new(schema(table).map_err(io)?);
    let mut writer = SerializedFileWriter::new(w, schema, Arc::new(props)).map_err(io)?;
    let mut cells = Vec::with_capacity(table.columns.len());
    let mut start = 0;
    while start < table.rows {
        let end = (start + ROW_GROUP_ROWS).min(table.rows);
        // One group's rows, column by column.
        let mut columns: Vec<Vec<Cell<'_>>> =
            vec![Vec::with_capacity(end - start); table.columns.len()];
        for i in start..end {
            table.row(i, &mut cells);
            for (c, cell) in cells.iter().enumerate() {
                columns[c].push(*cell);
            }
        }
        let mut group = writer.next_row_group().map_err(io)?;
        let mut c = 0;
        while let Some(mut column) = group.next_column().map_err(io)? {
            let values = &columns[c];
            let written = match table.columns[c].1 {
                Kind::F64 => {
                    let v: Vec<f64> = values
                        .iter()
                        .map(|x| if let Cell::F(f) = x { *f } else { f64::NAN })
                        .collect();
                    column.typed::<DoubleType>().write_batch(&v, None, None)
                }
                Kind::I64 => {
                    let v: Vec<i64> = values
                        .iter()
                        .map(|x| if let Cell::I(i) = x { *i } else { 0 })
                        .collect();
                    column.typed::<Int64Type>().write_batch(&v, None, None)
                }
                Kind::Str => {
                    let v: Vec<ByteArray> = values
                        .iter()
                        .map(|x| ByteArray::from(if let Cell::S(s) = x { *s } else { "" }))
                        .collect();
                    column.typed::<ByteArrayType>().write_batch(&v, None, None)
                }
            };
            written.map_err(io)?;
            column.close().map_err(io)?;
            c += 1;
        }
        group.close().map_err(io)?;
        start = end;
    }
    writer.close().map_err(io)?;
    Ok(())
}
