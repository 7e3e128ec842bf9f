//! The sweep table as data: the CSV a run writes, parsed once into typed columns that the maps,
//! the report and the JSON writer read.

use super::spec::SweepSpec;
use crate::error::{Error, Result};
use crate::model::Controller;
use std::borrow::Cow;

/// A text cell: the values a sweep writes (controller names, verdicts) borrowed from static
/// strings, so a row allocates nothing; anything else owned.
pub type Text = Cow<'static, str>;

/// `s` as a [`Text`] cell, borrowed when it is one of the values a sweep writes.
pub fn intern(s: &str) -> Text {
    const KNOWN: [&str; 7] = [
        "stable", "unstable", "marginal", "error", "iadrc", "fadrc", "ifadrc",
    ];
    match KNOWN.iter().find(|&&k| k == s) {
        Some(&k) => Cow::Borrowed(k),
        None => Cow::Owned(s.to_string()),
    }
}

/// One typed column.
#[derive(Debug, Clone, PartialEq)]
pub enum Column {
    /// Counts and indices (`index, p, q, unstable_count_eig, zero_roots`).
    Int(Vec<Option<i64>>),
    /// Axis values and measured quantities (`margin, margin_s, pole_re, pole_im, damping`, the axes).
    Float(Vec<Option<f64>>),
    /// `certified`.
    Bool(Vec<Option<bool>>),
    /// `controller`, `verdict` (`"error"` where a point was rejected).
    Text(Vec<Text>),
}

impl Column {
    /// The empty column of a header name's type.
    pub(crate) fn kind(name: &str) -> fn() -> Column {
        match name {
            "index" | "p" | "q" | "unstable_count_eig" | "zero_roots" | "robust_cells" => {
                || Column::Int(Vec::new())
            }
            "controller" | "verdict" | "robust" => || Column::Text(Vec::new()),
            "certified" => || Column::Bool(Vec::new()),
            _ => || Column::Float(Vec::new()),
        }
    }

    /// Parse and append one CSV cell; `false` when a non-empty cell is not a value of the column.
    fn push(&mut self, cell: &str) -> bool {
        let empty = cell.is_empty();
        match self {
            Column::Int(v) => {
                let x = cell.parse().ok();
                v.push(x);
                empty || x.is_some()
            }
            Column::Float(v) => {
                let x = cell.parse().ok();
                v.push(x);
                empty || x.is_some()
            }
            Column::Bool(v) => {
                let x = cell.parse().ok();
                v.push(x);
                empty || x.is_some()
            }
            Column::Text(v) => {
                v.push(intern(cell));
                true
            }
        }
    }

    fn len(&self) -> usize {
        match self {
            Column::Int(v) => v.len(),
            Column::Float(v) => v.len(),
            Column::Bool(v) => v.len(),
            Column::Text(v) => v.len(),
        }
    }

    /// Cell `i` as JSON: numbers as numbers (integral floats as integers, as in the CSV),
    /// empty cells as `null`.
    fn json(&self, i: usize) -> serde_json::Value {
        use serde_json::Value;
        match self {
            Column::Int(v) => v[i].map_or(Value::Null, Value::from),
            Column::Float(v) => v[i].map_or(Value::Null, |x| match format!("{x}").parse::<i64>() {
                Ok(n) => Value::from(n),
                Err(_) => serde_json::json!(x),
            }),
            Column::Bool(v) => v[i].map_or(Value::Null, Value::from),
            Column::Text(v) => Value::from(v[i].as_ref()),
        }
    }
}

/// A sweep table: the header and one typed column per header field.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepTable {
    /// Column names, in CSV order.
    pub header: Vec<String>,
    /// Columns, in the same order.
    pub columns: Vec<Column>,
}

impl SweepTable {
    /// A table with these columns and no rows.
    pub fn empty(header: &[String]) -> SweepTable {
        SweepTable {
            header: header.to_vec(),
            columns: header.iter().map(|h| Column::kind(h)()).collect(),
        }
    }

    /// Parse the CSV of a sweep (header line, then rows).
    ///
    /// ```
    /// use foadrc::sweep::SweepTable;
    /// let t = SweepTable::parse("index,controller,K,verdict,margin\n0,iadrc,1,stable,0.5\n").unwrap();
    /// assert_eq!(t.floats("margin").unwrap(), vec![Some(0.5)]);
    /// assert_eq!(t.texts("verdict").unwrap(), ["stable"]);
    /// ```
    pub fn parse(csv: &str) -> Result<SweepTable> {
        let mut lines = csv.lines();
        let header: Vec<String> = lines
            .next()
            .unwrap_or("")
            .split(',')
            .map(str::to_string)
            .collect();
        let mut columns: Vec<Column> = header.iter().map(|h| Column::kind(h)()).collect();
        for (k, line) in lines.enumerate() {
            let cells: Vec<&str> = line.split(',').collect();
            if cells.len() != header.len() {
                return Err(Error::Numerical(format!(
                    "sweep table row {k}: {} fields for {} columns",
                    cells.len(),
                    header.len()
                )));
            }
            for (col, cell) in columns.iter_mut().zip(cells) {
                if !col.push(cell) {
                    return Err(Error::Numerical(format!(
                        "sweep table row {k}: {cell:?} is not a value of its column"
                    )));
                }
            }
        }
        Ok(SweepTable { header, columns })
    }

    /// The rows of `parts` in order (all with `header`), with each column allocated once.
    pub fn concat(
        header: &[String],
        parts: impl IntoIterator<Item = SweepTable>,
    ) -> Result<SweepTable> {
        let parts: Vec<SweepTable> = parts.into_iter().collect();
        let rows = parts.iter().map(SweepTable::rows).sum();
        let mut table = SweepTable::empty(header);
        for c in table.columns.iter_mut() {
            match c {
                Column::Int(v) => v.reserve_exact(rows),
                Column::Float(v) => v.reserve_exact(rows),
                Column::Bool(v) => v.reserve_exact(rows),
                Column::Text(v) => v.reserve_exact(rows),
            }
        }
        for part in parts {
            table.append(part)?;
        }
        Ok(table)
    }

    /// Append the rows of `other` (same header).
    pub fn append(&mut self, other: SweepTable) -> Result<()> {
        if other.header != self.header {
            return Err(Error::Numerical(format!(
                "sweep table parts with different columns: {:?} and {:?}",
                self.header, other.header
            )));
        }
        for (a, b) in self.columns.iter_mut().zip(other.columns) {
            match (a, b) {
                (Column::Int(x), Column::Int(y)) => x.extend(y),
                (Column::Float(x), Column::Float(y)) => x.extend(y),
                (Column::Bool(x), Column::Bool(y)) => x.extend(y),
                (Column::Text(x), Column::Text(y)) => x.extend(y),
                _ => {
                    return Err(Error::Numerical(
                        "sweep table parts with different column types".into(),
                    ))
                }
            }
        }
        Ok(())
    }

    /// The table as the CSV a run writes (header line, then rows; numbers in shortest
    /// round-trip form, empty cells for missing values): `parse(t.to_csv()) == t`.
    pub fn to_csv(&self) -> String {
        let mut out = self.header.join(",");
        out.push('\n');
        for i in 0..self.rows() {
            for (k, c) in self.columns.iter().enumerate() {
                if k > 0 {
                    out.push(',');
                }
                match c {
                    Column::Int(v) => {
                        if let Some(x) = v[i] {
                            out.push_str(&x.to_string());
                        }
                    }
                    Column::Float(v) => {
                        if let Some(x) = v[i] {
                            crate::format::push_number(&mut out, x);
                        }
                    }
                    Column::Bool(v) => {
                        if let Some(x) = v[i] {
                            out.push_str(if x { "true" } else { "false" });
                        }
                    }
                    Column::Text(v) => out.push_str(&v[i]),
                }
            }
            out.push('\n');
        }
        out
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, Column::len)
    }

    fn column(&self, name: &str) -> Result<&Column> {
        self.header
            .iter()
            .position(|h| h == name)
            .map(|i| &self.columns[i])
            .ok_or_else(|| Error::invalid("outputs", name, "a column of the sweep table"))
    }

    /// A float column.
    pub fn floats(&self, name: &str) -> Result<&[Option<f64>]> {
        match self.column(name)? {
            Column::Float(v) => Ok(v),
            _ => Err(Error::invalid("outputs", name, "a numeric column")),
        }
    }

    /// An integer column (`index`, `p`, `q`, the counts, `robust_cells`).
    pub fn ints(&self, name: &str) -> Result<&[Option<i64>]> {
        match self.column(name)? {
            Column::Int(v) => Ok(v),
            _ => Err(Error::invalid("outputs", name, "an integer column")),
        }
    }

    /// A text column (`controller`, `verdict`, `robust`).
    pub fn texts(&self, name: &str) -> Result<&[Text]> {
        match self.column(name)? {
            Column::Text(v) => Ok(v),
            _ => Err(Error::invalid("outputs", name, "a text column")),
        }
    }

    /// The controller of every row.
    pub fn controllers(&self) -> Result<Vec<Controller>> {
        self.texts("controller")?
            .iter()
            .map(|c| c.parse())
            .collect()
    }

    /// The rows as JSON objects: numbers as numbers, empty fields as `null`, and the dominant
    /// pole's `pole_re`, `pole_im` columns as one `dominant_pole: {re, im}` object.
    pub fn json_rows(&self) -> Vec<serde_json::Value> {
        use serde_json::Value;
        let re = self.header.iter().position(|h| h == "pole_re");
        let im = self.header.iter().position(|h| h == "pole_im");
        (0..self.rows())
            .map(|i| {
                let mut row = serde_json::Map::new();
                for (k, (h, c)) in self.header.iter().zip(&self.columns).enumerate() {
                    match (re, im) {
                        (Some(r), Some(m)) if k == r => {
                            let pole = match (c.json(i), self.columns[m].json(i)) {
                                (Value::Null, _) | (_, Value::Null) => Value::Null,
                                (x, y) => serde_json::json!({"re": x, "im": y}),
                            };
                            row.insert("dominant_pole".into(), pole);
                        }
                        (Some(_), Some(m)) if k == m => {}
                        _ => {
                            row.insert(h.clone(), c.json(i));
                        }
                    }
                }
                Value::Object(row)
            })
            .collect()
    }

    /// The output contract's JSON document: `{"params": spec, "units": .., "rows": [..]}`.
    pub fn to_json(&self, spec: &SweepSpec) -> String {
        let doc = serde_json::json!({
            "params": spec,
            "units": crate::format::units(
                &["margin", "margin_s", "omega_o", "gain_margin_db", "phase_margin_deg", "delay_margin"]
                    .into_iter()
                    .enumerate()
                    .filter(|(i, n)| *i < 3 || self.header.iter().any(|h| h == n))
                    .map(|(_, n)| n)
                    .collect::<Vec<_>>(),
            ),
            "rows": self.json_rows(),
        });
        serde_json::to_string_pretty(&doc).unwrap_or_default() + "\n"
    }
}

/// The sweep table's JSON document (see [`SweepTable::to_json`]).
pub fn csv_to_json(csv: &str, spec: &SweepSpec) -> Result<String> {
    Ok(SweepTable::parse(csv)?.to_json(spec))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn typed_columns_and_json_as_the_csv_reads() {
        let csv = "index,controller,K,p,q,verdict,margin,certified\n\
                   0,iadrc,1,4,5,stable,0.25,true\n\
                   1,ifadrc,2.5,,,error,,\n";
        let t = SweepTable::parse(csv).unwrap();
        assert_eq!(t.rows(), 2);
        assert_eq!(
            t.controllers().unwrap(),
            [Controller::Iadrc, Controller::Ifadrc]
        );
        assert_eq!(t.floats("margin").unwrap(), [Some(0.25), None]);
        let rows = serde_json::Value::Array(t.json_rows());
        let json = &rows;
        assert_eq!(json[0]["K"], serde_json::json!(1));
        assert_eq!(json[1]["K"], serde_json::json!(2.5));
        assert_eq!(json[0]["certified"], serde_json::json!(true));
        assert!(json[1]["p"].is_null() && json[1]["margin"].is_null());
        assert!(t.floats("verdict").is_err() && t.texts("nope").is_err());
    }

    #[test]
    fn malformed_tables_are_errors() {
        assert!(SweepTable::parse("a,b\n1\n").is_err());
        assert!(SweepTable::parse("index,margin\nx,1\n").is_err());
    }
}
