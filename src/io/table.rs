//! Named numeric columns from a file: CSV (a header line, comma-separated numbers, `#` comment
//! lines) or Parquet (float and integer columns; nulls read as NaN so the data checks name
//! them). Chosen by the extension (`.parquet`/`.pq`), CSV otherwise.

use crate::error::{Error, Result};
use std::path::Path;

/// Columns in file order: `(name, values)`.
pub type Columns = Vec<(String, Vec<f64>)>;

/// Read `path` as CSV or Parquet.
///
/// ```
/// let dir = std::env::temp_dir().join(format!("foadrc-table-doc-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// let path = dir.join("log.csv");
/// std::fs::write(&path, "# a step\nt,u,y\n0,1,0\n0.1,1,0.2\n").unwrap();
/// let columns = foadrc::io::table::read_columns(&path).unwrap();
/// assert_eq!(columns[2], ("y".to_string(), vec![0.0, 0.2]));
/// std::fs::write(&path, "t,u,y\n0,1,oops\n").unwrap();
/// let err = foadrc::io::table::read_columns(&path).unwrap_err().to_string();
/// assert!(err.contains("line 2, column y"), "{err}");
/// ```
pub fn read_columns(path: &Path) -> Result<Columns> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    if ext == "parquet" || ext == "pq" {
        read_parquet(path)
    } else {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        parse_csv(&text).map_err(|reason| Error::io(path, reason))
    }
}

fn unquote(s: &str) -> &str {
    s.trim().trim_matches('"').trim()
}

/// Parse CSV text (the reason of a failure, with its line).
pub fn parse_csv(text: &str) -> std::result::Result<Columns, String> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (_, header) = lines
        .next()
        .ok_or("no header line (expected names such as t,u,y)")?;
    let names: Vec<String> = header.split(',').map(|n| unquote(n).to_string()).collect();
    if let Some(i) = names.iter().position(|n| n.is_empty()) {
        return Err(format!("the header names no column {}", i + 1));
    }
    let mut values: Vec<Vec<f64>> = vec![vec![]; names.len()];
    for (number, line) in lines {
        let cells: Vec<&str> = line.split(',').collect();
        if cells.len() != names.len() {
            return Err(format!(
                "line {}: {} fields, the header has {}",
                number + 1,
                cells.len(),
                names.len()
            ));
        }
        for (c, cell) in cells.iter().enumerate() {
            let cell = unquote(cell);
            let v = if cell.is_empty() {
                f64::NAN
            } else {
                cell.parse::<f64>().map_err(|_| {
                    format!(
                        "line {}, column {}: {cell:?} is not a number",
                        number + 1,
                        names[c]
                    )
                })?
            };
            values[c].push(v);
        }
    }
    Ok(names.into_iter().zip(values).collect())
}

fn read_parquet(path: &Path) -> Result<Columns> {
    use arrow_array::cast::AsArray;
    use arrow_array::types::{Float32Type, Float64Type, Int32Type, Int64Type};
    use arrow_schema::DataType;
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let reader = ParquetRecordBatchReaderBuilder::try_new(file)
        .map_err(|e| Error::io(path, e))?
        .build()
        .map_err(|e| Error::io(path, e))?;
    let mut out: Columns = vec![];
    for batch in reader {
        let batch = batch.map_err(|e| Error::io(path, e))?;
        let schema = batch.schema();
        for (c, field) in schema.fields().iter().enumerate() {
            let array = batch.column(c);
            let read: Vec<f64> = match field.data_type() {
                DataType::Float64 => array
                    .as_primitive::<Float64Type>()
                    .iter()
                    .map(|v| v.unwrap_or(f64::NAN))
                    .collect(),
                DataType::Float32 => array
                    .as_primitive::<Float32Type>()
                    .iter()
                    .map(|v| v.map_or(f64::NAN, f64::from))
                    .collect(),
                DataType::Int64 => array
                    .as_primitive::<Int64Type>()
                    .iter()
                    .map(|v| v.map_or(f64::NAN, |x| x as f64))
                    .collect(),
                DataType::Int32 => array
                    .as_primitive::<Int32Type>()
                    .iter()
                    .map(|v| v.map_or(f64::NAN, f64::from))
                    .collect(),
                _ => continue,
            };
            match out.iter_mut().find(|(n, _)| n == field.name()) {
                Some((_, v)) => v.extend(read),
                None => out.push((field.name().clone(), read)),
            }
        }
    }
    Ok(out)
}
