//! Command-line interface: argument parsing and output formatting only; all work is in the library.

use crate::charpoly::CharPoly;
use crate::error::{Error, Result};
use crate::model::Controller;
use crate::order::{Order, DEFAULT_Q_MAX};
use clap::{Parser, Subcommand, ValueEnum};
use serde_json::json;
use std::ffi::OsString;

/// foadrc: stability and frequency analysis of fractional-order ADRC.
#[derive(Debug, Parser)]
#[command(name = "foadrc", version, about)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Output format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// For people.
    Text,
    /// For programs.
    Json,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Print the closed-loop characteristic polynomial in w = s^(1/q) with symbolic coefficients.
    Derive {
        /// Controller: iadrc, fadrc or ifadrc.
        #[arg(long, value_parser = parse_controller)]
        controller: Controller,
        /// Fractional order of the plant, decimal (0.8) or fraction (4/5).
        #[arg(long, default_value = "0.8")]
        mu: String,
        /// Bound on the denominator q of the rational approximation of mu.
        #[arg(long, default_value_t = DEFAULT_Q_MAX)]
        q_max: u32,
        /// Output format.
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
}

fn parse_controller(s: &str) -> std::result::Result<Controller, String> {
    s.parse::<Controller>().map_err(|e| e.to_string())
}

/// Run the CLI with the given arguments; returns the process exit code.
pub fn run(args: impl IntoIterator<Item = OsString>) -> i32 {
    let cli = match Cli::try_parse_from(args) {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return code;
        }
    };
    match execute(cli) {
        Ok(out) => {
            print!("{out}");
            0
        }
        Err(e) => {
            eprintln!("error: {e}");
            1
        }
    }
}

fn execute(cli: Cli) -> Result<String> {
    match cli.command {
        Command::Derive {
            controller,
            mu,
            q_max,
            format,
        } => derive(controller, &mu, q_max, format),
    }
}

fn derive(controller: Controller, mu: &str, q_max: u32, format: Format) -> Result<String> {
    let order = Order::parse_with_bound(mu, q_max)?;
    let cp = CharPoly::derive(controller, order);
    Ok(match format {
        Format::Json => {
            let terms: Vec<_> = cp
                .terms
                .iter()
                .rev()
                .map(|t| json!({"power": t.power, "coefficient": t.coefficient.to_string()}))
                .collect();
            let v = json!({
                "controller": controller.name(),
                "mu": order.mu,
                "p": order.p,
                "q": order.q,
                "mu_error": order.error,
                "characteristic_in_s": cp.in_s.to_string(),
                "terms": terms,
            });
            serde_json::to_string_pretty(&v).map_err(|e| Error::Numerical(e.to_string()))? + "\n"
        }
        Format::Text => format!(
            "{} closed-loop characteristic polynomial\n\
             mu = {} ~ {}/{} (|mu - p/q| = {:.3e}), w = s^(1/{}), s = w^{}, s^mu = w^{}\n\
             in s and r = s^mu: {}\n\n{}",
            controller.name().to_uppercase(),
            order.mu,
            order.p,
            order.q,
            order.error,
            order.q,
            order.q,
            order.p,
            cp.in_s,
            cp.to_text()
        ),
    })
}
