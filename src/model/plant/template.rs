//! Plants with named parameters: `k/(T*s^alpha + 1)` is a [`PlantTemplate`] with the
//! parameters `k`, `T` (coefficients) and `alpha` (an exponent); [`PlantTemplate::instantiate`]
//! with values (`--set k=2.5`) gives the [`Plant`] every analysis takes. The robust analysis
//! evaluates the template itself over boxes of values.
//!
//! A value is a double; an exponent's value is read as the shortest decimal that rounds to it
//! (`1.2` is exactly 6/5), as exponents typed in the expression are.

use super::parse::Parser;
use super::terms::push_term;
pub use super::terms::{TemplatePower, TemplateTerm, RESERVED};
use super::{Plant, PlantTerm, Power};
use crate::error::{Error, Result};
use std::collections::BTreeMap;

/// Values of a plant's named parameters (`--set NAME=VALUE`, Python `params={...}`).
pub type PlantValues = BTreeMap<String, f64>;

/// A parsed plant expression whose named parameters are still symbols.
///
/// ```
/// use foadrc::model::plant::{PlantTemplate, PlantValues, Power};
/// let t = PlantTemplate::parse("k/(T*s^alpha + 1)").unwrap();
/// assert_eq!(t.names(), ["k", "T", "alpha"]);
/// let values = PlantValues::from([("k".into(), 2.5), ("T".into(), 120.0), ("alpha".into(), 1.2)]);
/// let g = t.instantiate(&values).unwrap();
/// assert_eq!(g.denominator[0].power, Power::Rational { num: 6, den: 5 });
/// assert_eq!(g.numerator[0].coefficient, 2.5);
/// let missing = t.instantiate(&PlantValues::new()).unwrap_err().to_string();
/// assert!(missing.contains("--set k=VALUE"), "{missing}");
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct PlantTemplate {
    /// The expression as given (trimmed).
    pub text: String,
    /// Terms of `N(s)`.
    pub numerator: Vec<TemplateTerm>,
    /// Terms of `D(s)`.
    pub denominator: Vec<TemplateTerm>,
    /// Named parameters in order of first appearance, with the byte where each first appears.
    pub(super) names: Vec<(String, usize)>,
}

impl PlantTemplate {
    /// Parse an expression (the grammar of [`super`], with named parameters).
    pub fn parse(text: &str) -> Result<PlantTemplate> {
        let parsed = Parser::template(text).map_err(|e| match (delay_written_in(text), e) {
            (Some(tau), Error::Parse { name, input, reason }) => Error::Parse {
                name,
                input,
                reason: format!(
                    "{}; a delay is not part of the expression: write the rational part in --plant and give the delay with --delay{} (Python: delay=)",
                    reason.split("; expected N/D").next().unwrap_or(&reason),
                    tau.map(|t| format!(" {t}")).unwrap_or_else(|| " SECONDS".into())
                ),
            },
            (_, e) => e,
        });
        let (numerator, denominator, names) = parsed?;
        // `exp(-0.8*s)` also reads as a product with a parameter named exp: still a delay.
        if let Some(tau) = delay_written_in(text) {
            return Err(Error::Parse {
                name: "plant",
                input: text.to_string(),
                reason: format!(
                    "it holds a delay (exp(-tau s)); a delay is not part of the expression: write the rational part in --plant and give the delay with --delay{} (Python: delay=)",
                    tau.map(|t| format!(" {t}")).unwrap_or_else(|| " SECONDS".into())
                ),
            });
        }
        Ok(PlantTemplate {
            text: text.trim().to_string(),
            numerator,
            denominator,
            names,
        })
    }

    /// The named parameters, in order of first appearance.
    pub fn names(&self) -> Vec<&str> {
        self.names.iter().map(|(n, _)| n.as_str()).collect()
    }

    /// The index of a named parameter.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|(n, _)| n == name)
    }

    /// Is the named parameter `i` an exponent somewhere?
    pub fn is_exponent(&self, i: usize) -> bool {
        self.terms().any(|t| t.power == TemplatePower::Named(i))
    }

    /// All terms, numerator first.
    pub fn terms(&self) -> impl Iterator<Item = &TemplateTerm> {
        self.numerator.iter().chain(&self.denominator)
    }

    /// The plant at these values: every named parameter needs one, and every value must name
    /// a parameter of this plant.
    pub fn instantiate(&self, values: &PlantValues) -> Result<Plant> {
        for name in values.keys() {
            check_name(name)?;
            if self.index(name).is_none() {
                let known = if self.names.is_empty() {
                    "this plant has no named parameters".to_string()
                } else {
                    format!("its named parameters are {}", self.names().join(", "))
                };
                let known = if name == "k" {
                    format!("{known} (the proportional gain is K)")
                } else {
                    known
                };
                return Err(Error::Parse {
                    name: "set",
                    input: name.clone(),
                    reason: format!("the plant {} has no parameter {name:?}; {known}", self.text),
                });
            }
        }
        let mut resolved = Vec::with_capacity(self.names.len());
        for (name, at) in &self.names {
            match values.get(name) {
                Some(&v) if v.is_finite() => resolved.push(v),
                Some(&v) => {
                    return Err(Error::InvalidParameter {
                        name: "set",
                        value: format!("{name}={v}"),
                        expected: "a finite value",
                    })
                }
                None => {
                    let column = self.text[..(*at).min(self.text.len())].chars().count() + 1;
                    return Err(Error::Parse {
                        name: "plant",
                        input: self.text.clone(),
                        reason: format!(
                            "column {column}: unknown name {name:?}: a named parameter needs a value (--set {name}=VALUE)"
                        ),
                    });
                }
            }
        }
        let side = |terms: &[TemplateTerm], which: &str| -> Result<Vec<PlantTerm>> {
            let mut out: Vec<PlantTerm> = Vec::new();
            for t in terms {
                let mut coefficient = t.coefficient;
                for &f in &t.factors {
                    coefficient *= resolved[f];
                }
                if !coefficient.is_finite() {
                    return Err(Error::invalid(
                        "set",
                        self.values_text(&resolved),
                        "values whose products in the plant's coefficients stay finite",
                    ));
                }
                let power = match t.power {
                    TemplatePower::Fixed(p) => p,
                    TemplatePower::Named(i) => {
                        Parser::exponent_value(resolved[i]).map_err(|why| {
                            Error::InvalidParameter {
                                name: "set",
                                value: format!(
                                    "{}={} (an exponent of s: {why})",
                                    self.names[i].0, resolved[i]
                                ),
                                expected: "an exponent value >= 0 with at most 9 digits, up to 20",
                            }
                        })?
                    }
                };
                let term = PlantTerm {
                    coefficient,
                    parameter: t.parameter,
                    power,
                };
                push_term(&mut out, term, || {
                    Error::invalid(
                        "plant",
                        self.text.clone(),
                        "at most 40 terms on either side",
                    )
                })?;
            }
            if out.is_empty() {
                return Err(Error::InvalidParameter {
                    name: "set",
                    value: format!(
                        "{} (the {which} of {} vanishes)",
                        self.values_text(&resolved),
                        self.text
                    ),
                    expected: "values at which the plant's numerator and denominator are nonzero",
                });
            }
            Ok(out)
        };
        Ok(Plant {
            text: self.text.clone(),
            numerator: side(&self.numerator, "numerator")?,
            denominator: side(&self.denominator, "denominator")?,
            delay: 0.0,
            params: values.clone(),
        })
    }

    fn values_text(&self, values: &[f64]) -> String {
        self.names
            .iter()
            .zip(values)
            .map(|((n, _), v)| format!("{n}={}", crate::format::number(*v)))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// Whether `text` writes a delay `exp(-T*s)` / `e^(-T*s)` into the expression, and `T` when it
/// reads as a number.
fn delay_written_in(text: &str) -> Option<Option<String>> {
    let compact: String = text.chars().filter(|c| !c.is_whitespace()).collect();
    let lower = compact.to_ascii_lowercase();
    let at = ["exp(", "e^(", "e^-", "exp^("]
        .iter()
        .filter_map(|p| lower.find(p).map(|i| i + p.len()))
        .min()?;
    // The exponent's argument (up to its closing parenthesis) must hold s to be a delay.
    let argument: String = lower[at..].chars().take_while(|c| *c != ')').collect();
    if !argument.contains('s') {
        return None;
    }
    let rest = lower[at..].trim_start_matches(['(', '-']);
    let number: String = rest
        .chars()
        .take_while(|c| c.is_ascii_digit() || *c == '.' || *c == 'e')
        .collect();
    let tau = number
        .trim_end_matches('e')
        .parse::<f64>()
        .ok()
        .filter(|t| t.is_finite() && *t > 0.0)
        .map(|_| number.trim_end_matches('e').to_string());
    Some(tau)
}

/// The exact exponent a parameter's value stands for: the shortest decimal that rounds to it
/// (`1.2` is 6/5), or why it cannot be an exponent (negative, too many digits, above 20).
pub fn exponent_value(value: f64) -> std::result::Result<Power, String> {
    Parser::exponent_value(value)
}

/// Check a parameter name given to `--set` (or a spec, or Python): an identifier that is none
/// of [`RESERVED`].
pub fn check_name(name: &str) -> Result<()> {
    let ident = name
        .chars()
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    if !ident {
        return Err(Error::invalid(
            "set",
            name,
            "NAME=VALUE with NAME an identifier (letters, digits, _) of the plant expression",
        ));
    }
    if RESERVED.contains(&name) {
        return Err(Error::invalid(
            "set",
            name,
            "a plant parameter's own name: s, mu, a0, b0 (use --a0, --b0), the controller's b, K, beta1, beta2, omega_o and delay are taken",
        ));
    }
    Ok(())
}

/// Parse `NAME=VALUE` items (`--set`): names checked, values finite, no name twice.
pub fn parse_values(items: &[String]) -> Result<PlantValues> {
    let mut out = PlantValues::new();
    for item in items {
        let (name, value) = item
            .split_once('=')
            .ok_or_else(|| Error::invalid("set", item.as_str(), "NAME=VALUE, e.g. --set k=2.5"))?;
        let name = name.trim();
        check_name(name)?;
        let v: f64 = value
            .trim()
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite())
            .ok_or_else(|| {
                Error::invalid("set", item.as_str(), "NAME=VALUE with a finite number")
            })?;
        if out.insert(name.to_string(), v).is_some() {
            return Err(Error::invalid("set", item.as_str(), "each name set once"));
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_complex::Complex64 as C64;

    fn values(items: &[(&str, f64)]) -> PlantValues {
        items.iter().map(|(n, v)| (n.to_string(), *v)).collect()
    }

    #[test]
    fn a_template_instantiates_to_the_plant_written_with_numbers() {
        let t = PlantTemplate::parse("k/(T*s^alpha + c*s^beta + 1)").unwrap();
        assert_eq!(t.names(), ["k", "T", "alpha", "c", "beta"]);
        assert!(t.is_exponent(2) && t.is_exponent(4) && !t.is_exponent(1));
        let g = t
            .instantiate(&values(&[
                ("k", 2.5),
                ("T", 120.0),
                ("alpha", 1.2),
                ("c", 15.0),
                ("beta", 0.6),
            ]))
            .unwrap();
        let h = Plant::parse("2.5/(120*s^1.2 + 15*s^0.6 + 1)").unwrap();
        assert_eq!(
            (&g.numerator, &g.denominator),
            (&h.numerator, &h.denominator)
        );
        assert_eq!(g.text, "k/(T*s^alpha + c*s^beta + 1)");
    }

    #[test]
    fn like_terms_merge_after_substitution() {
        // k*s + 2*s with k = 1 is 3*s; with alpha = 1, s^alpha merges with s.
        let t = PlantTemplate::parse("1/(k*s + 2*s + s^alpha + 1)").unwrap();
        let g = t
            .instantiate(&values(&[("k", 1.0), ("alpha", 1.0)]))
            .unwrap();
        assert_eq!(g.denominator.len(), 2);
        assert_eq!(g.denominator[0].coefficient, 4.0);
        // k*k is k squared.
        let sq = PlantTemplate::parse("k*k/(s + 1)").unwrap();
        assert_eq!(
            sq.instantiate(&values(&[("k", 3.0)])).unwrap().numerator[0].coefficient,
            9.0
        );
    }

    #[test]
    fn bad_names_and_values_are_named() {
        for (text, what) in [
            ("1/(s^0.8 + K)", "controller parameter"),
            ("1/(s^0.8 + omega_o)", "controller parameter"),
            ("1/(s^a0 + 1)", "not \"a0\""),
            ("1/(delay*s + 1)", "controller parameter"),
        ] {
            let e = PlantTemplate::parse(text).unwrap_err().to_string();
            assert!(e.contains(what), "{text}: {e}");
        }
        let t = PlantTemplate::parse("k/(s^alpha + 1)").unwrap();
        for (vals, what) in [
            (values(&[("k", 1.0)]), "--set alpha=VALUE"),
            (values(&[("k", 1.0), ("alpha", -0.5)]), ">= 0"),
            (values(&[("k", 1.0), ("alpha", 25.0)]), "largest"),
            (values(&[("k", 1.0), ("alpha", 0.1234567891)]), "digits"),
            (values(&[("k", 0.0), ("alpha", 1.0)]), "numerator"),
            (
                values(&[("k", 1.0), ("alpha", 1.0), ("x", 2.0)]),
                "k, alpha",
            ),
            (values(&[("k", 1.0), ("alpha", 1.0), ("K", 2.0)]), "taken"),
        ] {
            let e = t.instantiate(&vals).unwrap_err().to_string();
            assert!(e.contains(what), "{vals:?}: {e}");
        }
        assert!(parse_values(&["k=2.5".into(), "T = 120".into()]).is_ok());
        for bad in ["k", "k=x", "k=inf", "2k=1", "mu=1"] {
            let e = parse_values(&[bad.into()]).unwrap_err().to_string();
            assert!(e.contains("set"), "{bad}: {e}");
        }
        assert!(parse_values(&["k=1".into(), "k=2".into()]).is_err());
    }

    /// Issue 38: a plant written as a product of factors is expanded exactly (exponents add as
    /// rationals, named factors collect) and keeps the user's text; its response equals the
    /// product of the factors' responses computed directly with complex powers.
    #[test]
    fn a_product_of_factors_is_expanded_exactly() {
        let text = "k*(a*s^0.5 + 1)/((T1*s^0.7 + 1)*(T2*s + 1))";
        let v = values(&[("k", 2.0), ("a", 0.3), ("T1", 4.0), ("T2", 0.5)]);
        let g = PlantTemplate::parse(text).unwrap().instantiate(&v).unwrap();
        assert_eq!(g.text, text);
        let expanded = Plant::parse("(0.6*s^0.5 + 2)/(2*s^1.7 + 4*s^0.7 + 0.5*s + 1)").unwrap();
        let key = |p: &Plant| {
            let mut d: Vec<_> = p
                .denominator
                .iter()
                .map(|t| (t.power.value(0.0), t.coefficient))
                .collect();
            d.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut n: Vec<_> = p
                .numerator
                .iter()
                .map(|t| (t.power.value(0.0), t.coefficient))
                .collect();
            n.sort_by(|a, b| a.0.total_cmp(&b.0));
            (n, d)
        };
        assert_eq!(key(&g), key(&expanded));
        assert_eq!(g.common_denominator(), 10); // 1.7 = 17/10 exactly
        for s in [
            C64::new(0.3, 2.0),
            C64::new(-1.0, 0.5),
            C64::new(5.0, -40.0),
        ] {
            let direct =
                2.0 * (0.3 * s.powf(0.5) + 1.0) / ((4.0 * s.powf(0.7) + 1.0) * (0.5 * s + 1.0));
            let ours = g.response(s, 0.8, 0.0, 0.0);
            assert!(
                (ours - direct).norm() <= 1e-14 * direct.norm(),
                "{s}: {ours} vs {direct}"
            );
        }
        // Whole powers of a sum, and products with mu and named exponents times a constant.
        let cube = Plant::parse("1/(s + 1)^3").unwrap();
        let cubed = Plant::parse("1/(s^3 + 3*s^2 + 3*s + 1)").unwrap();
        assert_eq!(key(&cube), key(&cubed));
        let t = PlantTemplate::parse("k*(s^alpha + 2)/((s^mu + a0)*3)").unwrap();
        assert_eq!(t.names(), ["k", "alpha"]);
        assert!(t.is_exponent(1));
    }

    #[test]
    fn products_that_cannot_be_expanded_say_why() {
        for (text, what) in [
            ("1/((T*s^alpha + 1)*(s + 1))", "write that product expanded"),
            ("1/((s^mu + 1)*(s + 1))", "no single exponent"),
            (
                "1/(s + 1)*(s + 2)",
                "the whole denominator goes in parentheses",
            ),
            (
                "1/(s + 1)/(s + 2)",
                "the whole denominator goes in parentheses",
            ),
            ("1/(s + 1)^0.5", "whole power"),
            ("1/(s + 1)^9", "whole power"),
            ("1/((a0*s + 1)*(b0*s + 1))", "two of a0, b0"),
            ("1/(s^15 + 1)^2", "largest accepted"),
            ("2*(s + 1)*", "found end of input"),
        ] {
            let e = PlantTemplate::parse(text).unwrap_err().to_string();
            assert!(e.contains(what), "{text}: {e}");
        }
    }
}
