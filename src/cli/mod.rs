//! The command line (the `foadrc` binary is [`run`], the Python package calls [`document`]): one
//! module per command (its `Args` and `run`), shared flag groups in `args`. Commands only parse,
//! call the library and format; every check and every orchestration step is in the library, so
//! a design script gets the same behaviour.

mod args;
mod audit;
mod boundary;
mod derive;
mod export;
mod figures;
mod frequency;
mod identify;
mod margins;
mod progress;
mod report;
mod robust;
mod simulate;
mod stability;
mod sweep;
mod tune;

pub use tune::interrupted;

use clap::{Parser, Subcommand};
use std::ffi::OsString;
use std::io::Write;

/// foadrc: stability and frequency analysis of fractional-order ADRC.
#[derive(Debug, Parser)]
#[command(name = "foadrc", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Print the closed-loop characteristic polynomial in w = s^(1/q) with symbolic coefficients.
    Derive(derive::Args),
    /// Roots of the characteristic polynomial, Matignon verdict and margin, poles in s.
    Stability(stability::Args),
    /// Gain, phase and delay margins at every crossing, Ms, Mt, bandwidth and noise gain.
    Margins(margins::Args),
    /// Frequency response (magnitude in dB, unwrapped phase in degrees) of a derived transfer function.
    Bode(frequency::BodeArgs),
    /// Mismatch Delta = 1 - j w G_o(j w) of the compensated object against 1/s and its MSE |Delta|^2.
    Mse(frequency::MseArgs),
    /// Audit the paper's printed closed forms (eq. 15-19, 22-25) against the derivation.
    Audit(audit::Args),
    /// Sweep parameters into a stability table (and maps for two axes), in parallel and in chunks.
    Sweep(sweep::Args),
    /// Join shard directories of one sweep into the table an unsharded run gives.
    Merge(sweep::MergeArgs),
    /// Critical values of one parameter: every change of verdict, bisected to 1e-9 relative.
    Boundary(boundary::Args),
    /// Stability (and Ms) proven over a box of uncertain plant parameters, or a certified-unstable point.
    Robust(robust::Args),
    /// Choose K and omega_o: the best worst-case settling, ITAE, bandwidth or load rejection over an uncertainty box under robustness and effort limits (or, --objective margin, the largest sector margin).
    Tune(tune::Args),
    /// The main job: reproduce the paper and its verification as a Markdown report with figures.
    Report(report::Args),
    /// Write the paper's figures (Fig. 4-9 frequency domain, Fig. 10 roots, Fig. 11-14 time domain) as CSV, PNG, SVG.
    Figures(figures::Args),
    /// Step response of the sampled loop (exact plant, discrete controller), or of the continuous loop.
    Simulate(simulate::Args),
    /// Write the discrete controller (observer + law, as `simulate` runs it) as C99 and coefficients.
    Export(export::Args),
    /// Fit a fractional-order plant to logged t, u, y or frequency data: estimates, 95 % intervals, identifiability, and the --plant/--set/--uncertain flags for robust and tune.
    Identify(identify::Args),
}

/// What a command produced: the text for stdout, and pictures to draw after it is written
/// (so a failing picture never loses the data).
pub struct Outcome {
    text: String,
    pictures: Option<(args::PictureArgs, foadrc::output::plot::Figure)>,
}

impl Outcome {
    /// Text and a figure for the `--png` / `--svg` files.
    pub fn with_figure(
        text: String,
        pictures: args::PictureArgs,
        figure: foadrc::output::plot::Figure,
    ) -> Outcome {
        Outcome {
            text,
            pictures: Some((pictures, figure)),
        }
    }
}

impl From<String> for Outcome {
    fn from(text: String) -> Outcome {
        Outcome {
            text,
            pictures: None,
        }
    }
}

/// Run the CLI with the given arguments; returns the process exit code. A closed stdout (a
/// pipe into `head`) ends the program quietly with 0.
pub fn run(args: impl IntoIterator<Item = OsString>) -> i32 {
    let cli = match Cli::try_parse_from(args) {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return code;
        }
    };
    let outcome = match execute(cli.command) {
        Ok(o) => o,
        Err(e) => {
            eprintln!("error: {e}");
            return 1;
        }
    };
    let mut stdout = std::io::stdout().lock();
    let written = stdout
        .write_all(outcome.text.as_bytes())
        .and_then(|_| stdout.flush());
    let mut code = match written {
        Ok(()) => 0,
        // The reader went away (`| head`): not an error of ours.
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => 0,
        Err(e) => {
            eprintln!("error: writing to stdout: {e}");
            1
        }
    };
    if let Some((pictures, figure)) = outcome.pictures {
        if let Err(e) = pictures.draw(&figure) {
            eprintln!("error: {e} (the data was written to stdout first)");
            code = 1;
        }
    }
    code
}

/// One command's stdout as a string, for callers that are not a shell (the Python package): `args`
/// are the words after `foadrc` (`["stability", "--mu", "0.8", "--format", "json"]`). Nothing is
/// printed and no `--png` / `--svg` picture is drawn; a flag clap rejects is an
/// [`foadrc::Error::Usage`] with clap's message, any other error is the one the CLI prints
/// after `error: `.
///
/// ```
/// let json = foadrc::cli::document(["stability", "--format", "json"]).unwrap();
/// assert!(json.contains("\"verdict\": \"stable\""));
/// let err = foadrc::cli::document(["stability", "--mu", "2.5"]).unwrap_err();
/// assert!(err.to_string().contains("mu"));
/// ```
pub fn document<I, T>(args: I) -> foadrc::Result<String>
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let words = std::iter::once(OsString::from("foadrc")).chain(args.into_iter().map(Into::into));
    let cli = Cli::try_parse_from(words)
        .map_err(|e| foadrc::Error::Usage(e.render().to_string().trim().to_string()))?;
    execute(cli.command).map(|o| o.text)
}

/// `identify` on data in memory (the Python package's arrays): `words` are the flags after
/// `foadrc identify` without `--data`; `data` is one data set or several time logs (a joint
/// fit); `validate` replaces `--validate`'s file. Returns stdout.
pub fn identify_document<I, T>(
    data: Vec<foadrc::analysis::identify::Data>,
    validate: Option<foadrc::analysis::identify::Data>,
    words: I,
) -> foadrc::Result<String>
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let mut head: Vec<OsString> = ["foadrc", "identify"].map(OsString::from).into();
    for i in 0..data.len().max(1) {
        head.push("--data".into());
        head.push(if data.len() > 1 {
            format!("(arrays {})", i + 1).into()
        } else {
            "(arrays)".into()
        });
    }
    let words = head.into_iter().chain(words.into_iter().map(Into::into));
    let cli = Cli::try_parse_from(words)
        .map_err(|e| foadrc::Error::Usage(e.render().to_string().trim().to_string()))?;
    match cli.command {
        Command::Identify(a) => identify::run_with(a, data, validate).map(|o| o.text),
        _ => Err(foadrc::Error::Usage(
            "identify: not the identify command".into(),
        )),
    }
}

fn execute(command: Command) -> foadrc::Result<Outcome> {
    let text = match command {
        Command::Bode(a) => return frequency::run_bode(a),
        Command::Mse(a) => return frequency::run_mse(a),
        Command::Simulate(a) => return simulate::run(a),
        Command::Identify(a) => return identify::run(a),
        Command::Derive(a) => derive::run(a),
        Command::Stability(a) => stability::run(a),
        Command::Margins(a) => margins::run(a),
        Command::Robust(a) => robust::run(a),
        Command::Audit(a) => audit::run(a),
        Command::Sweep(a) => sweep::run(a),
        Command::Merge(a) => sweep::run_merge(a),
        Command::Boundary(a) => boundary::run(a),
        Command::Tune(a) => tune::run(a),
        Command::Report(a) => report::run(a),
        Command::Figures(a) => figures::run(a),
        Command::Export(a) => export::run(a),
    };
    text.map(Outcome::from)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(args: &[&str]) -> Command {
        let mut all = vec!["foadrc"];
        all.extend_from_slice(args);
        Cli::try_parse_from(all).expect("parses").command
    }

    #[test]
    fn every_command_parses_with_its_defaults() {
        use clap::CommandFactory;
        Cli::command().debug_assert();
        assert!(matches!(
            parse(&["derive", "--controller", "iadrc"]),
            Command::Derive(_)
        ));
        assert!(matches!(parse(&["stability"]), Command::Stability(_)));
        assert!(matches!(
            parse(&["boundary", "--vary", "K", "--from", "-1", "--to", "2"]),
            Command::Boundary(_)
        ));
        assert!(matches!(
            parse(&["sweep", "--axis", "a0=-5,5", "--k", "-3"]),
            Command::Sweep(_)
        ));
    }

    #[test]
    fn unknown_values_are_parse_errors() {
        for bad in [
            &["derive"][..],
            &["stability", "--controller", "pid"],
            &["stability", "--format", "xml"],
            &["figures", "--only", "some"],
        ] {
            let mut all = vec!["foadrc"];
            all.extend_from_slice(bad);
            assert!(Cli::try_parse_from(all).is_err(), "{bad:?}");
        }
    }
}
