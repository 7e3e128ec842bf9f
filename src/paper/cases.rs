//! The paper's cases, written once: the frequency figures' grid and parameters, the families of
//! Fig. 5-7, the readings of "loop gain variation" in Fig. 12-14. The report and `foadrc figures`
//! both read them from here.

use crate::analysis::simulate::SimConfig;
use crate::math::fractional::FracMethod;
use crate::math::grid::log_space;
use crate::model::{Controller, Params, PAPER};
use serde::Serialize;

/// The frequency band of Fig. 4-9: `(lo, hi, points)`, 50 points per decade.
pub const FIGURE_BAND: (f64, f64, usize) = (1e-2, 1e6, 401);

/// The frequency grid of the figures.
pub fn figure_grid() -> Vec<f64> {
    log_space(FIGURE_BAND.0, FIGURE_BAND.1, FIGURE_BAND.2)
}

/// `a0` of Fig. 4-9 (the paper gives a0 = 10, omega_o = 1600; K does not enter `G_o`).
pub const FREQUENCY_A0: f64 = 10.0;
/// `omega_o` of Fig. 4-9.
pub const FREQUENCY_OMEGA_O: f64 = 1600.0;
/// `mu` of Fig. 4, 6, 7 and of Fig. 8.
pub const FREQUENCY_MU: f64 = 0.6;
/// `mu` of Fig. 9.
pub const FIG9_MU: f64 = 0.9;

/// Parameters of the frequency figures at `a0`, `omega_o` (`b0 = b = 1`, `K` = the paper's).
pub fn frequency_params(a0: f64, omega_o: f64) -> Params {
    Params::with_omega_o(a0, PAPER.b0, PAPER.b0, PAPER.k, omega_o)
}

/// One member of an MSE family.
#[derive(Debug, Clone, PartialEq)]
pub struct MseCase {
    /// Legend label (`"mu = 0.2"`).
    pub label: String,
    /// Plant order.
    pub mu: f64,
    /// `a0`.
    pub a0: f64,
    /// `omega_o`.
    pub omega_o: f64,
}

/// Which parameter a family of Fig. 5-7 varies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Varied {
    /// Fig. 5.
    Mu,
    /// Fig. 6.
    A0,
    /// Fig. 7.
    OmegaO,
}

impl Varied {
    /// The parameter's name.
    pub fn name(self) -> &'static str {
        match self {
            Varied::Mu => "mu",
            Varied::A0 => "a0",
            Varied::OmegaO => "omega_o",
        }
    }
}

/// A family of MSE curves (Fig. 5-7): one parameter varied, the others at Fig. 4's values.
#[derive(Debug, Clone, PartialEq)]
pub struct MseFamily {
    /// Figure id (`"fig5"`).
    pub id: &'static str,
    /// Caption.
    pub caption: &'static str,
    /// The varied parameter.
    pub varied: Varied,
    /// Its values.
    pub values: Vec<f64>,
}

impl MseFamily {
    /// `"mu in {0.2, 0.4, 0.6, 0.8}"`.
    pub fn description(&self) -> String {
        let v: Vec<String> = self.values.iter().map(|x| x.to_string()).collect();
        format!("{} in {{{}}}", self.varied.name(), v.join(", "))
    }

    /// The members.
    pub fn cases(&self) -> Vec<MseCase> {
        self.values
            .iter()
            .map(|&v| {
                let (mu, a0, omega_o) = match self.varied {
                    Varied::Mu => (v, FREQUENCY_A0, FREQUENCY_OMEGA_O),
                    Varied::A0 => (FREQUENCY_MU, v, FREQUENCY_OMEGA_O),
                    Varied::OmegaO => (FREQUENCY_MU, FREQUENCY_A0, v),
                };
                MseCase {
                    label: format!("{} = {v}", self.varied.name()),
                    mu,
                    a0,
                    omega_o,
                }
            })
            .collect()
    }
}

/// Fig. 5, 6 and 7.
pub fn mse_families() -> [MseFamily; 3] {
    [
        MseFamily {
            id: "fig5",
            caption: "Fig. 5: MSE under different mu (a0 = 10, omega_o = 1600)",
            varied: Varied::Mu,
            values: vec![0.2, 0.4, 0.6, 0.8],
        },
        MseFamily {
            id: "fig6",
            caption: "Fig. 6: MSE under different a0 (mu = 0.6, omega_o = 1600)",
            varied: Varied::A0,
            values: vec![1.0, 10.0, 100.0],
        },
        MseFamily {
            id: "fig7",
            caption: "Fig. 7: MSE under different omega_o (mu = 0.6, a0 = 10)",
            varied: Varied::OmegaO,
            values: vec![400.0, 800.0, 1600.0, 3200.0],
        },
    ]
}

/// The two readings of "loop gain variation" in Fig. 12-14.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GainReading {
    /// The plant gain `b0` varies, the controller's estimate `b = 1` is held.
    PlantGain,
    /// The controller gain `K` varies, `b = b0 = 1`.
    ControllerGain,
}

/// Values of each reading; the nominal one is the paper's.
pub const PLANT_GAINS: [f64; 3] = [0.5, 1.0, 2.0];
/// See [`PLANT_GAINS`].
pub const CONTROLLER_GAINS: [f64; 3] = [75.0, 150.0, 300.0];

/// What a step-response curve is, so that claims find it without reading labels.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CurveKey {
    /// Controller.
    pub controller: Controller,
    /// The discretisation of `s^mu` in the controller.
    pub method: FracMethod,
    /// For Fig. 12-14: the reading and the varied value.
    pub gain: Option<(GainReading, f64)>,
}

impl CurveKey {
    /// Is this the paper's nominal value of its reading (or a curve without one)?
    pub fn is_nominal(&self) -> bool {
        match self.gain {
            None => true,
            Some((GainReading::PlantGain, g)) => g == PAPER.b0,
            Some((GainReading::ControllerGain, k)) => k == PAPER.k,
        }
    }
}

/// One simulated curve of a time figure.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeCurve {
    /// Legend label.
    pub label: String,
    /// What it is.
    pub key: CurveKey,
    /// The set-up.
    pub config: SimConfig,
}

/// A panel of a time figure.
#[derive(Debug, Clone, PartialEq)]
pub struct TimePanel {
    /// Title.
    pub title: String,
    /// Curves.
    pub curves: Vec<TimeCurve>,
}

/// A time-domain figure (Fig. 11-14).
#[derive(Debug, Clone, PartialEq)]
pub struct TimeFigure {
    /// Figure id.
    pub id: &'static str,
    /// Caption.
    pub caption: String,
    /// Panels.
    pub panels: Vec<TimePanel>,
    /// Also the continuous loop (dashed) beside each sampled curve.
    pub with_continuous: bool,
}

fn three_controllers(method: FracMethod) -> Vec<TimeCurve> {
    Controller::ALL
        .iter()
        .map(|&c| {
            let mut config = SimConfig::paper(c);
            config.method = method;
            TimeCurve {
                label: c.name().to_uppercase(),
                key: CurveKey {
                    controller: c,
                    method,
                    gain: None,
                },
                config,
            }
        })
        .collect()
}

fn gain_curves(c: Controller, reading: GainReading) -> Vec<TimeCurve> {
    let values = match reading {
        GainReading::PlantGain => PLANT_GAINS,
        GainReading::ControllerGain => CONTROLLER_GAINS,
    };
    values
        .iter()
        .map(|&v| {
            let mut config = SimConfig::paper(c);
            let label = match reading {
                GainReading::PlantGain => {
                    config.params.b0 = v;
                    format!("b0 = {v} (b = 1)")
                }
                GainReading::ControllerGain => {
                    config.params.k = v;
                    format!("K = {v} (b = b0 = 1)")
                }
            };
            TimeCurve {
                label,
                key: CurveKey {
                    controller: c,
                    method: config.method,
                    gain: Some((reading, v)),
                },
                config,
            }
        })
        .collect()
}

/// The figure id of the loop-gain figure of `c` (Fig. 12, 13, 14).
pub fn gain_figure_id(c: Controller) -> &'static str {
    match c {
        Controller::Iadrc => "fig12",
        Controller::Fadrc => "fig13",
        Controller::Ifadrc => "fig14",
    }
}

/// The paper's "discrete order 5", read as the order-5 CFE of the Tustin operator.
pub const PAPER_CFE: FracMethod = FracMethod::Cfe { order: 5 };

/// Fig. 11 (GL, with the continuous loop), its CFE-5 variant, and Fig. 12-14.
pub fn time_figures() -> Vec<TimeFigure> {
    let mut out = vec![
        TimeFigure {
            id: "fig11",
            caption: "Fig. 11: step responses, K = 150, omega_o = 400, 1/(s^0.8 + 10), 8 kHz, Grünwald–Letnikov (dashed: continuous loop)".into(),
            panels: vec![TimePanel {
                title: "three controllers (GL, 8 kHz)".into(),
                curves: three_controllers(FracMethod::Gl),
            }],
            with_continuous: true,
        },
        TimeFigure {
            id: "fig11_cfe5",
            caption: "Fig. 11 with the paper's 'discrete order 5': CFE of the Tustin operator, order 5, 8 kHz".into(),
            panels: vec![TimePanel {
                title: "three controllers (CFE order 5, 8 kHz)".into(),
                curves: three_controllers(PAPER_CFE),
            }],
            with_continuous: false,
        },
    ];
    for c in Controller::ALL {
        let id = gain_figure_id(c);
        let name = c.name().to_uppercase();
        out.push(TimeFigure {
            id,
            caption: format!(
                "{}: {name} step responses with loop gain variation (two readings)",
                id.replace("fig", "Fig. ")
            ),
            panels: vec![
                TimePanel {
                    title: format!("{name}: plant gain b0 varied, b held"),
                    curves: gain_curves(c, GainReading::PlantGain),
                },
                TimePanel {
                    title: format!("{name}: controller gain K varied, b = b0"),
                    curves: gain_curves(c, GainReading::ControllerGain),
                },
            ],
            with_continuous: false,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn families_vary_one_parameter_around_fig4() {
        for f in mse_families() {
            let cases = f.cases();
            assert_eq!(cases.len(), f.values.len());
            let fixed = |c: &MseCase| match f.varied {
                Varied::Mu => (c.a0, c.omega_o, 0.0),
                Varied::A0 => (c.mu, c.omega_o, 0.0),
                Varied::OmegaO => (c.mu, c.a0, 0.0),
            };
            assert!(cases.windows(2).all(|w| fixed(&w[0]) == fixed(&w[1])));
        }
        assert_eq!(
            mse_families()[0].description(),
            "mu in {0.2, 0.4, 0.6, 0.8}"
        );
        let g = figure_grid();
        assert_eq!((g.len(), g[0], g[400]), (401, 1e-2, 1e6));
    }

    #[test]
    fn every_gain_figure_has_one_nominal_curve_per_reading() {
        for fig in time_figures()
            .iter()
            .filter(|f| f.id.starts_with("fig1") && f.id != "fig11" && f.id != "fig11_cfe5")
        {
            for panel in &fig.panels {
                assert_eq!(
                    panel.curves.iter().filter(|c| c.key.is_nominal()).count(),
                    1
                );
            }
        }
    }
}
