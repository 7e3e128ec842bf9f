//! The sweep table as data.

/// The sweep table as a JSON array of row objects (numbers as numbers, empty fields as null).
pub fn csv_to_json(csv: &str) -> String {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let rows: Vec<serde_json::Value> = lines
        .map(|l| {
            let mut m = serde_json::Map::new();
            for (k, v) in header.iter().zip(l.split(',')) {
                let val = if v.is_empty() {
                    serde_json::Value::Null
                } else if let Ok(i) = v.parse::<i64>() {
                    i.into()
                } else if let Ok(f) = v.parse::<f64>() {
                    serde_json::json!(f)
                } else if v == "true" || v == "false" {
                    (v == "true").into()
                } else {
                    v.into()
                };
                m.insert(k.to_string(), val);
            }
            serde_json::Value::Object(m)
        })
        .collect();
    serde_json::to_string_pretty(&rows).unwrap_or_default() + "\n"
}
