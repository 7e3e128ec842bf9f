//! `foadrc audit`: the paper's printed closed forms against the derivation.

use super::args::{to_json, OutputFormat, TEXT_JSON};
use foadrc::output::contract;
use foadrc::paper::audit;
use foadrc::Result;

/// Flags of `audit`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Output format: text (a Markdown table) or json.
    #[arg(long, value_enum, default_value_t = OutputFormat::Text)]
    format: OutputFormat,
}

/// Run `audit`.
pub fn run(a: Args) -> Result<String> {
    let format = a.format.require(TEXT_JSON)?;
    let rows = audit::run();
    match format {
        OutputFormat::Json => to_json(&contract::document(
            serde_json::json!({}),
            &[],
            serde_json::json!({ "rows": rows }),
        )),
        _ => Ok(audit::to_markdown(&rows)),
    }
}
