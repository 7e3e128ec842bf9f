//! Flag groups shared by several commands, parsed once into library values.

use clap::ValueEnum;
use foadrc::analysis::frequency::Grid;
use foadrc::model::{Plant, PAPER};
use foadrc::output::plot::Drawable;
use foadrc::sweep::Base;
use foadrc::{CharPoly, Controller, Error, Order, Params, Result};
use std::path::PathBuf;

/// Parse a controller name for clap.
pub fn parse_controller(s: &str) -> std::result::Result<Controller, String> {
    s.parse::<Controller>().map_err(|e| e.to_string())
}

/// Output format; each command accepts the subset it can write (see [`OutputFormat::require`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum OutputFormat {
    /// For people: aligned text (Markdown for `audit`).
    Text,
    /// For programs: JSON.
    Json,
    /// CSV with a header line (tables only).
    Csv,
}

impl OutputFormat {
    /// This format if the command accepts it, otherwise an error listing the accepted ones.
    pub fn require(self, accepted: &'static [OutputFormat]) -> Result<OutputFormat> {
        if accepted.contains(&self) {
            return Ok(self);
        }
        Err(Error::invalid(
            "format",
            self.name(),
            match accepted {
                [OutputFormat::Text, OutputFormat::Json] => "text or json for this command",
                [OutputFormat::Json, OutputFormat::Csv] => "json or csv for this command",
                _ => "text, json or csv",
            },
        ))
    }

    fn name(self) -> &'static str {
        match self {
            OutputFormat::Text => "text",
            OutputFormat::Json => "json",
            OutputFormat::Csv => "csv",
        }
    }
}

/// Text or JSON.
pub const TEXT_JSON: &[OutputFormat] = &[OutputFormat::Text, OutputFormat::Json];
/// JSON or CSV.
pub const JSON_CSV: &[OutputFormat] = &[OutputFormat::Json, OutputFormat::Csv];
/// All three.
pub const ANY: &[OutputFormat] = &[OutputFormat::Text, OutputFormat::Json, OutputFormat::Csv];

/// One loop's plant and controller parameters; every flag defaults to Section V of the paper.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct PointArgs {
    /// Fractional order of the plant, decimal (0.8) or fraction (4/5) [paper: 0.8].
    #[arg(long)]
    pub mu: Option<String>,
    /// Plant pole parameter a0 in b0/(s^mu + a0) [paper: 10].
    #[arg(long, allow_negative_numbers = true)]
    pub a0: Option<f64>,
    /// Plant gain b0 [paper: 1].
    #[arg(long, allow_negative_numbers = true)]
    pub b0: Option<f64>,
    /// Controller's gain estimate b [default: b0].
    #[arg(long, allow_negative_numbers = true)]
    pub b: Option<f64>,
    /// Proportional gain K [paper: 150].
    #[arg(long = "k", alias = "K", allow_negative_numbers = true)]
    pub k: Option<f64>,
    /// Observer bandwidth omega_o in rad/s (beta1 = 2 omega_o, beta2 = omega_o^2) [paper: 400].
    #[arg(long = "omega-o", alias = "omega_o", allow_negative_numbers = true)]
    pub omega_o: Option<f64>,
    /// Observer gain beta1 (overrides 2 omega_o).
    #[arg(long, allow_negative_numbers = true)]
    pub beta1: Option<f64>,
    /// Observer gain beta2 (overrides omega_o^2).
    #[arg(long, allow_negative_numbers = true)]
    pub beta2: Option<f64>,
    /// Bound on the denominator q of the rational approximation of mu [default: 100].
    #[arg(long)]
    pub q_max: Option<u32>,
    /// The true plant N/D, sums of coefficient*s^exponent, e.g. "1/(s^1.5 + 3*s^0.5 + 4)";
    /// coefficients may use a0, b0, exponents mu [default: "b0/(s^mu + a0)"]. The controller keeps
    /// its design model: --mu is the order the observer assumes, --b its gain estimate.
    #[arg(long)]
    pub plant: Option<String>,
    /// Input delay of the plant in seconds, e^(-s tau) [default: 0].
    #[arg(long, allow_negative_numbers = true)]
    pub delay: Option<f64>,
    /// A named parameter of --plant, NAME=VALUE (repeat: --set k=2.5 --set alpha=1.2); an
    /// exponent's value is read exactly (1.2 = 6/5).
    #[arg(long = "set", value_name = "NAME=VALUE", allow_hyphen_values = true)]
    pub set: Vec<String>,
}

/// `a0 = 10, b0 = 1` with only those of the two that the plant `plant` (its text) uses: a
/// user plant without `a0` is not described by one.
pub fn plant_quantities(plant: &str, params: &Params) -> String {
    use foadrc::model::PlantParameter;
    // A plant's display text may carry its delay: the terms are before it.
    let terms = plant.split(" with input delay").next().unwrap_or(plant);
    let Ok(template) = foadrc::model::plant::PlantTemplate::parse(terms) else {
        return format!("a0 = {}, b0 = {}", params.a0, params.b0);
    };
    let uses = |p: PlantParameter| template.terms().any(|t| t.parameter == Some(p));
    let mut parts = Vec::new();
    if uses(PlantParameter::A0) {
        parts.push(format!("a0 = {}", params.a0));
    }
    if uses(PlantParameter::B0) {
        parts.push(format!("b0 = {}", params.b0));
    }
    parts.join(", ")
}

impl PointArgs {
    /// The plant in force (the paper's unless `--plant` / `--delay` are given).
    pub fn plant(&self) -> Result<Plant> {
        Plant::from_flags(self.plant.as_deref(), &self.plant_values()?)?
            .with_delay(self.delay.unwrap_or(0.0))
    }

    /// The values of `--set`.
    pub fn plant_values(&self) -> Result<foadrc::model::plant::PlantValues> {
        foadrc::model::plant::parse_values(&self.set)
    }

    /// The characteristic polynomial of `controller` at `order` on the plant in force.
    pub fn charpoly(&self, controller: Controller, order: Order) -> Result<CharPoly> {
        CharPoly::with_plant(controller, order, &self.plant()?, self.q_max())
    }

    /// The bound on `q` in force.
    pub fn q_max(&self) -> u32 {
        self.q_max.unwrap_or(foadrc::math::order::DEFAULT_Q_MAX)
    }

    /// The default `b` of a user plant: its high-frequency gain (the ratio of the leading
    /// coefficients of `N` and `D`), with that ratio's text.
    fn derived_b(&self, order: &Order) -> Result<(f64, String)> {
        let plant = self.plant()?;
        let (a0, b0) = (self.a0.unwrap_or(PAPER.a0), self.b0.unwrap_or(PAPER.b0));
        let (gain, relative) = plant.high_frequency_gain(order.value(), a0, b0);
        if relative < 0.0 {
            return Err(foadrc::Error::invalid(
                "plant",
                &plant,
                "a proper plant for the default b (N of order at most D's: an improper plant has no high-frequency gain); give --b to use it anyway",
            ));
        }
        Ok((
            gain,
            format!(
                "the plant's high-frequency gain (leading coefficients of N over D, G ~ {} / s^{} as s -> infinity)",
                foadrc::format::significant(gain, 6),
                foadrc::format::number(relative)
            ),
        ))
    }

    /// Which loop values were defaulted, and from what, for a user plant (the paper's plant
    /// takes the paper's values, which need no statement): `b` from the plant, `K`, `omega_o`
    /// and `mu` from the paper.
    pub fn defaulted(&self) -> Result<Vec<String>> {
        if self.plant.is_none() {
            return Ok(vec![]);
        }
        let (order, _) = self.resolve()?;
        let mut out = Vec::new();
        if self.b.is_none() {
            let (b, from) = self.derived_b(&order)?;
            out.push(format!(
                "b = {} defaulted to {from}; give --b to set it",
                foadrc::format::significant(b, 6)
            ));
        }
        if self.k.is_none() {
            out.push(format!(
                "K = {} is the paper's default, not derived from this plant; give --k (or design with tune)",
                PAPER.k
            ));
        }
        if self.omega_o.is_none() && (self.beta1.is_none() || self.beta2.is_none()) {
            out.push(format!(
                "omega_o = {} rad/s is the paper's default, not derived from this plant; give --omega-o (or design with tune)",
                PAPER.omega_o
            ));
        }
        if self.mu.is_none() {
            out.push(format!(
                "mu = {} (the observer's order) is the paper's default; give --mu",
                PAPER.mu
            ));
        }
        Ok(out)
    }

    /// The JSON echo of a loop ([`contract::loop_params`]) with, for a user plant, the values
    /// that were defaulted and from what (`defaulted`, see [`Self::defaulted`]).
    pub fn echo(
        &self,
        controller: Controller,
        order: &Order,
        params: &Params,
        extra: &[(&str, serde_json::Value)],
    ) -> Result<serde_json::Value> {
        let mut echo =
            foadrc::output::contract::loop_params(controller, order, self.q_max(), params, extra);
        foadrc::output::contract::drop_unused_plant_values(&mut echo, &self.plant()?);
        let defaulted = self.defaulted()?;
        if let (false, serde_json::Value::Object(m)) = (defaulted.is_empty(), &mut echo) {
            m.insert("defaulted".into(), serde_json::json!(defaulted));
        }
        Ok(echo)
    }

    /// The notes of the defaulted values for an output in `format` (text only; JSON carries
    /// them in `params.defaulted`).
    pub fn notes_for(&self, format: OutputFormat) -> Result<String> {
        if format == OutputFormat::Text {
            self.defaulted_notes()
        } else {
            Ok(String::new())
        }
    }

    /// `note: ...` lines of the defaulted values (for text outputs).
    pub fn defaulted_notes(&self) -> Result<String> {
        Ok(self
            .defaulted()?
            .iter()
            .map(|d| format!("note: {d}\n"))
            .collect())
    }

    /// The validated order and parameters of one loop (unset flags: the paper's values).
    pub fn resolve(&self) -> Result<(Order, Params)> {
        let base = Base::default();
        let order = Order::parse_with_bound(
            self.mu.as_deref().unwrap_or(PAPER.mu),
            self.q_max.unwrap_or(base.q_max),
        )?;
        let b = match self.b {
            Some(b) => Some(b),
            None if self.plant.is_some() => Some(self.derived_b(&order)?.0),
            None => None,
        };
        let params = Params::from_gains(
            self.a0.unwrap_or(PAPER.a0),
            self.b0.unwrap_or(PAPER.b0),
            b,
            self.k.unwrap_or(PAPER.k),
            self.omega_o.unwrap_or(PAPER.omega_o),
            self.beta1,
            self.beta2,
        )?;
        Ok((order, params))
    }

    /// `base` with the given flags applied and validated (for sweeps, boundaries, tuning, which
    /// vary `omega_o` with the bandwidth parametrisation and so take no `beta1`/`beta2`).
    pub fn apply(&self, mut base: Base) -> Result<Base> {
        for (name, v) in [("beta1", self.beta1), ("beta2", self.beta2)] {
            if let Some(v) = v {
                return Err(Error::invalid(
                    name,
                    v,
                    "not used here: sweeps, boundaries and tuning set beta1 = 2 omega_o, beta2 = omega_o^2 (give --omega-o)",
                ));
            }
        }
        if let Some(m) = &self.mu {
            base.mu = Order::parse_with_bound(m, self.q_max.unwrap_or(base.q_max))?.mu;
        }
        for (v, slot) in [
            (self.a0, &mut base.a0),
            (self.b0, &mut base.b0),
            (self.k, &mut base.k),
            (self.omega_o, &mut base.omega_o),
        ] {
            if let Some(v) = v {
                *slot = v;
            }
        }
        if self.b.is_some() {
            base.b = self.b;
        }
        if let Some(q) = self.q_max {
            base.q_max = q;
        }
        if self.plant.is_some() {
            base.plant = self.plant.clone();
        }
        let values = self.plant_values()?;
        if !values.is_empty() {
            base.plant_params = values;
        }
        if let Some(d) = self.delay {
            base.delay = d;
        }
        base.validate()?;
        Ok(base)
    }
}

/// Frequency grid flags.
#[derive(Debug, Clone, clap::Args)]
pub struct GridArgs {
    /// Frequencies in rad/s: lo:hi:n (logarithmic) or a comma-separated list (default: two
    /// decades beyond the loop's characteristic frequencies).
    #[arg(long)]
    pub omega: Option<String>,
}

impl GridArgs {
    /// The frequencies for this loop.
    pub fn points(&self, params: &Params, mu: f64) -> Result<Vec<f64>> {
        Ok(match &self.omega {
            Some(text) => Grid::parse(text)?.points(),
            None => Grid::default_for(params, mu).points(),
        })
    }
}

/// Picture files to draw besides the table.
#[derive(Debug, Clone, clap::Args)]
pub struct PictureArgs {
    /// Also draw the result as PNG.
    #[arg(long)]
    pub png: Option<PathBuf>,
    /// Also draw the result as SVG.
    #[arg(long)]
    pub svg: Option<PathBuf>,
}

impl PictureArgs {
    /// Check the file names before any work: `--png` takes a `.png` name, `--svg` an `.svg`
    /// one (the format follows the extension; anything else is refused).
    pub fn check(&self) -> Result<()> {
        for (flag, path, ext) in [("png", &self.png, "png"), ("svg", &self.svg, "svg")] {
            if let Some(p) = path {
                let given = p.extension().and_then(|e| e.to_str()).unwrap_or("");
                if !given.eq_ignore_ascii_case(ext) {
                    return Err(Error::invalid(
                        flag,
                        p.display(),
                        if ext == "png" {
                            "a file name ending in .png (accepted: --png FILE.png, --svg FILE.svg)"
                        } else {
                            "a file name ending in .svg (accepted: --png FILE.png, --svg FILE.svg)"
                        },
                    ));
                }
            }
        }
        Ok(())
    }

    /// Draw `figure` into the requested files, creating missing directories.
    pub fn draw(&self, figure: &impl Drawable) -> Result<()> {
        self.check()?;
        for path in self.png.iter().chain(&self.svg) {
            if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
                std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
            }
            // A killed earlier run's temporary of this very file goes (nothing else beside it).
            crate::io::remove_temporaries_of(path)?;
        }
        if let Some(p) = &self.png {
            figure.write_png(p)?;
        }
        if let Some(p) = &self.svg {
            figure.write_svg(p)?;
        }
        Ok(())
    }
}

/// `LO:HI` with finite numbers.
pub fn range_arg(name: &'static str, text: &str) -> Result<(f64, f64)> {
    let bad = || Error::invalid(name, text, "LO:HI with finite numbers");
    let (a, b) = text.split_once(':').ok_or_else(bad)?;
    Ok((
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    ))
}

/// Serialise for stdout (pretty, with a final newline).
pub fn to_json<T: serde::Serialize>(value: &T) -> Result<String> {
    serde_json::to_string_pretty(value)
        .map(|s| s + "\n")
        .map_err(|e| Error::Numerical(format!("JSON output: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn point_defaults_are_the_paper() {
        let (order, params) = PointArgs::default().resolve().unwrap();
        assert_eq!((order.p, order.q), (4, 5));
        assert_eq!(params, Params::paper());
        assert_eq!(
            PointArgs::default().apply(Base::default()).unwrap(),
            Base::default()
        );
    }

    #[test]
    fn flags_override_and_betas_are_refused_where_unused() {
        let a = PointArgs {
            b: Some(2.0),
            beta1: Some(5.0),
            beta2: Some(6.0),
            omega_o: Some(-1.0),
            ..PointArgs::default()
        };
        let (_, p) = a.resolve().unwrap(); // omega_o unused when both betas are given
        assert_eq!((p.b, p.beta1, p.beta2), (2.0, 5.0, 6.0));
        let e = a.apply(Base::default()).unwrap_err().to_string();
        assert!(e.contains("beta1"), "{e}");
    }

    #[test]
    fn formats_and_ranges() {
        assert!(OutputFormat::Csv.require(TEXT_JSON).is_err());
        assert_eq!(OutputFormat::Csv.require(ANY).unwrap(), OutputFormat::Csv);
        assert_eq!(range_arg("r", "1:2e3").unwrap(), (1.0, 2000.0));
        assert!(range_arg("r", "1-2")
            .unwrap_err()
            .to_string()
            .contains("LO:HI"));
    }
}

/// The actuator's limits (simulate, export, tune).
#[derive(Debug, Clone, Default, clap::Args)]
pub struct ActuatorArgs {
    /// Largest applied control u (the actuator's upper limit; --u-min defaults to -u_max).
    #[arg(long, allow_negative_numbers = true)]
    pub u_max: Option<f64>,
    /// Smallest applied control u [default: -u_max].
    #[arg(long, allow_negative_numbers = true)]
    pub u_min: Option<f64>,
    /// Largest slew rate |du/dt| of the applied control, per second.
    #[arg(long, allow_negative_numbers = true)]
    pub rate_max: Option<f64>,
}

impl ActuatorArgs {
    /// The limits (none without a flag); the observer is fed the applied u (anti-windup).
    pub fn actuator(&self) -> Result<foadrc::model::Actuator> {
        foadrc::model::Actuator::new(self.u_max, self.u_min, self.rate_max)
    }

    /// The flags' echo for JSON `params` (none without a flag).
    pub fn echo(&self) -> Vec<(&'static str, serde_json::Value)> {
        let mut v = Vec::new();
        for (name, value) in [
            ("u_max", self.u_max),
            ("u_min", self.u_min),
            ("rate_max", self.rate_max),
        ] {
            if let Some(x) = value {
                v.push((name, serde_json::json!(x)));
            }
        }
        v
    }
}
