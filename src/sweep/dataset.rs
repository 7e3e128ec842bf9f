//! The sweep table as a Parquet dataset: one part file per chunk (`chunks/part-NNNNNN.parquet`),
//! typed columns (floats as `f64`, counts as `i64`, `certified` as boolean, `controller` and
//! `verdict` dictionary-encoded strings), zstd-compressed, with the spec, the foadrc version and
//! the part's first row index in the file metadata. pandas, polars, DuckDB and Spark read the
//! `chunks/` directory as one table.

use super::table::{intern, Column, SweepTable, Text};
use crate::error::{Error, Result};
use crate::io::write_atomic_bytes;
use arrow_array::types::Int32Type;
use arrow_array::{
    Array, ArrayRef, BooleanArray, DictionaryArray, Float64Array, Int64Array, RecordBatch,
    StringArray,
};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::arrow::ArrowWriter;
use parquet::basic::{Compression, ZstdLevel};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use std::path::Path;
use std::sync::Arc;

/// Metadata key of the part's first row index.
pub const FIRST_ROW_KEY: &str = "foadrc.first_row";
/// Metadata key of the sweep's spec (JSON, as in `spec.json`).
pub const SPEC_KEY: &str = "foadrc.spec";
/// Metadata key of the foadrc version that wrote the file.
pub const VERSION_KEY: &str = "foadrc.version";

fn arrow_err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::io(path, format!("Parquet: {e}"))
}

/// The Arrow schema of a table (every column nullable, as empty CSV cells are).
fn schema(table: &SweepTable) -> Schema {
    let fields: Vec<Field> = table
        .header
        .iter()
        .zip(&table.columns)
        .map(|(name, c)| {
            let t = match c {
                Column::Int(_) => DataType::Int64,
                Column::Float(_) => DataType::Float64,
                Column::Bool(_) => DataType::Boolean,
                Column::Text(_) => {
                    DataType::Dictionary(Box::new(DataType::Int32), Box::new(DataType::Utf8))
                }
            };
            Field::new(name, t, true)
        })
        .collect();
    Schema::new(fields)
}

fn array(c: &Column) -> ArrayRef {
    match c {
        Column::Int(v) => Arc::new(v.iter().copied().collect::<Int64Array>()),
        Column::Float(v) => Arc::new(v.iter().copied().collect::<Float64Array>()),
        Column::Bool(v) => Arc::new(v.iter().copied().collect::<BooleanArray>()),
        Column::Text(v) => Arc::new(
            v.iter()
                .map(|s| s.as_ref())
                .collect::<DictionaryArray<Int32Type>>(),
        ),
    }
}

/// The bytes of one part: `table` (the rows of one chunk, `first_row` its first index) with
/// `spec_json` and the version in the metadata. Deterministic: the same rows give the same bytes.
pub fn part_bytes(table: &SweepTable, first_row: u64, spec_json: &str) -> Result<Vec<u8>> {
    let here = Path::new("<part>");
    let schema = Arc::new(schema(table));
    let batch = RecordBatch::try_new(schema.clone(), table.columns.iter().map(array).collect())
        .map_err(|e| arrow_err(here, e))?;
    let props = WriterProperties::builder()
        .set_compression(Compression::ZSTD(
            ZstdLevel::try_new(3).map_err(|e| arrow_err(here, e))?,
        ))
        .set_key_value_metadata(Some(vec![
            KeyValue::new(FIRST_ROW_KEY.into(), first_row.to_string()),
            KeyValue::new(SPEC_KEY.into(), spec_json.to_string()),
            KeyValue::new(VERSION_KEY.into(), env!("CARGO_PKG_VERSION").to_string()),
        ]))
        .build();
    let mut writer =
        ArrowWriter::try_new(Vec::new(), schema, Some(props)).map_err(|e| arrow_err(here, e))?;
    writer.write(&batch).map_err(|e| arrow_err(here, e))?;
    writer.into_inner().map_err(|e| arrow_err(here, e))
}

/// Write one part atomically (see [`part_bytes`]).
pub fn write_part(path: &Path, table: &SweepTable, first_row: u64, spec_json: &str) -> Result<()> {
    write_atomic_bytes(path, &part_bytes(table, first_row, spec_json)?)
}

/// A part's row count and first row index, from its footer alone (`None`: missing, unreadable
/// or not one of ours).
pub fn part_extent(path: &Path) -> Option<(u64, u64)> {
    let file = std::fs::File::open(path).ok()?;
    let builder = ParquetRecordBatchReaderBuilder::try_new(file).ok()?;
    let meta = builder.metadata().file_metadata();
    let first = meta
        .key_value_metadata()?
        .iter()
        .find(|kv| kv.key == FIRST_ROW_KEY)?
        .value
        .as_ref()?
        .parse()
        .ok()?;
    Some((first, meta.num_rows() as u64))
}

/// Read one part (or any Parquet file of ours) back into a table.
pub fn read_part(path: &Path) -> Result<SweepTable> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let reader = ParquetRecordBatchReaderBuilder::try_new(file)
        .map_err(|e| arrow_err(path, e))?
        .build()
        .map_err(|e| arrow_err(path, e))?;
    let mut out: Option<SweepTable> = None;
    for batch in reader {
        let batch = batch.map_err(|e| arrow_err(path, e))?;
        let table = from_batch(&batch).map_err(|e| arrow_err(path, e))?;
        match &mut out {
            None => out = Some(table),
            Some(t) => t.append(table)?,
        }
    }
    out.ok_or_else(|| arrow_err(path, "no record batch"))
}

fn from_batch(batch: &RecordBatch) -> std::result::Result<SweepTable, String> {
    let schema = batch.schema();
    let mut header = Vec::new();
    let mut columns = Vec::new();
    for (field, col) in schema.fields().iter().zip(batch.columns()) {
        header.push(field.name().clone());
        let any = col.as_any();
        let column = if let Some(a) = any.downcast_ref::<Int64Array>() {
            Column::Int(a.iter().collect())
        } else if let Some(a) = any.downcast_ref::<Float64Array>() {
            Column::Float(a.iter().collect())
        } else if let Some(a) = any.downcast_ref::<BooleanArray>() {
            Column::Bool(a.iter().collect())
        } else if let Some(a) = any.downcast_ref::<DictionaryArray<Int32Type>>() {
            let values = a
                .values()
                .as_any()
                .downcast_ref::<StringArray>()
                .ok_or_else(|| format!("column {}: dictionary of non-strings", field.name()))?;
            Column::Text(
                a.keys()
                    .iter()
                    .map(|k| k.map_or(Text::default(), |k| intern(values.value(k as usize))))
                    .collect(),
            )
        } else if let Some(a) = any.downcast_ref::<StringArray>() {
            Column::Text(a.iter().map(|s| intern(s.unwrap_or_default())).collect())
        } else {
            return Err(format!(
                "column {}: unexpected type {}",
                field.name(),
                col.data_type()
            ));
        };
        columns.push(column);
    }
    Ok(SweepTable { header, columns })
}
