//! The numbers behind Fig. 4-9 and the feedback-controller gains.

use crate::analysis::frequency::{mismatch, response, Object, Target};
use crate::error::Result;
use crate::model::{Controller, Params};
use crate::paper::cases::{
    figure_grid, frequency_params, mse_families, MseFamily, Varied, FIG9_MU, FIGURE_BAND,
    FREQUENCY_A0, FREQUENCY_MU, FREQUENCY_OMEGA_O,
};
use crate::paper::figures::NYQUIST_8KHZ;
use serde::Serialize;

/// Ratios of the Fig. 4 mismatches at chosen frequencies.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MsePoint {
    /// Frequency (rad/s).
    pub omega: f64,
    /// `e_io`.
    pub e_io: f64,
    /// `e_ifo`.
    pub e_ifo: f64,
    /// `e_fo` against `1/s^mu`.
    pub e_fo_fractional: f64,
}

/// How much a family of MSE curves (Fig. 5-7) moves when one parameter changes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FamilySpread {
    /// Figure id.
    pub figure: String,
    /// The varied parameter and its values.
    pub varied: String,
    /// The varied parameter (for lookups; not written to report.json).
    #[serde(skip)]
    pub varied_parameter: Varied,
    /// Frequency band (rad/s).
    pub band: (f64, f64),
    /// `max over omega of (max_j e_io - min_j e_io)`.
    pub io_absolute: f64,
    /// The same for `e_ifo`.
    pub ifo_absolute: f64,
    /// `max over omega of log10(max_j e_io / min_j e_io)` (decades).
    pub io_decades: f64,
    /// The same for `e_ifo`.
    pub ifo_decades: f64,
}

/// Largest deviation of a compensated object from `1/s` over the figure band.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BodeDeviation {
    /// Controller.
    pub controller: Controller,
    /// Plant order.
    pub mu: f64,
    /// `max |20 log10 |G_o(j w)| + 20 log10 w|` (dB).
    pub max_db: f64,
    /// `max |arg G_o(j w) + 90 deg|` (deg, wrapped to [-180, 180)).
    pub max_deg: f64,
}

/// The frequency-domain numbers of the report.
pub(super) struct FrequencyNumbers {
    pub mse_points: Vec<MsePoint>,
    pub mse_min_ratio: (f64, f64),
    pub family_spreads: Vec<FamilySpread>,
    pub high_band_mu_spread: FamilySpread,
    pub bode_deviations: Vec<BodeDeviation>,
    pub controller_gains: Vec<(Controller, Vec<f64>)>,
}

/// The band of the "high-frequency estimation" claim after Fig. 9 (rad/s).
pub const HIGH_BAND: (f64, f64) = (1e4, 1e6);

/// Frequencies (rad/s) of the Fig. 4 table.
pub const MSE_TABLE_OMEGAS: [f64; 4] = [1.0, 100.0, 1e4, 1e6];

pub(super) fn numbers() -> Result<FrequencyNumbers> {
    let (mse_points, mse_min_ratio) = mse_numbers()?;
    let families = mse_families();
    let band = (FIGURE_BAND.0, FIGURE_BAND.1);
    Ok(FrequencyNumbers {
        mse_points,
        mse_min_ratio,
        family_spreads: families
            .iter()
            .map(|f| spread(f, band))
            .collect::<Result<_>>()?,
        high_band_mu_spread: spread(&families[0], HIGH_BAND)?,
        bode_deviations: bode_deviations()?,
        controller_gains: controller_gains()?,
    })
}

fn mse_numbers() -> Result<(Vec<MsePoint>, (f64, f64))> {
    let p = frequency_params(FREQUENCY_A0, FREQUENCY_OMEGA_O);
    let at = MSE_TABLE_OMEGAS;
    let mu = FREQUENCY_MU;
    let io = mismatch(Controller::Iadrc, mu, &p, &at, Target::Integrator)?;
    let ifo = mismatch(Controller::Ifadrc, mu, &p, &at, Target::Integrator)?;
    let fo = mismatch(Controller::Fadrc, mu, &p, &at, Target::FractionalIntegrator)?;
    let points = (0..at.len())
        .map(|i| MsePoint {
            omega: at[i],
            e_io: io.mse[i],
            e_ifo: ifo.mse[i],
            e_fo_fractional: fo.mse[i],
        })
        .collect();
    let grid = figure_grid();
    let io = mismatch(Controller::Iadrc, mu, &p, &grid, Target::Integrator)?;
    let ifo = mismatch(Controller::Ifadrc, mu, &p, &grid, Target::Integrator)?;
    let min_ratio = grid
        .iter()
        .zip(io.mse.iter().zip(&ifo.mse))
        .map(|(&w, (a, b))| (a / b, w))
        .fold((f64::INFINITY, 0.0), |m, r| if r.0 < m.0 { r } else { m });
    Ok((points, min_ratio))
}

/// How much `e_io` and `e_ifo` move across `family` within `band`.
fn spread(family: &MseFamily, band: (f64, f64)) -> Result<FamilySpread> {
    let grid: Vec<f64> = figure_grid()
        .into_iter()
        .filter(|w| *w >= band.0 * (1.0 - 1e-12) && *w <= band.1 * (1.0 + 1e-12))
        .collect();
    let mut curves = [Vec::new(), Vec::new()];
    for case in family.cases() {
        let p = frequency_params(case.a0, case.omega_o);
        for (k, c) in [Controller::Iadrc, Controller::Ifadrc]
            .into_iter()
            .enumerate()
        {
            curves[k].push(mismatch(c, case.mu, &p, &grid, Target::Integrator)?.mse);
        }
    }
    let measure = |family: &[Vec<f64>]| -> (f64, f64) {
        (0..grid.len()).fold((0.0f64, 0.0f64), |(abs, dec), i| {
            let (lo, hi) = family.iter().fold((f64::INFINITY, 0.0f64), |(l, h), e| {
                (l.min(e[i]), h.max(e[i]))
            });
            (abs.max(hi - lo), dec.max((hi / lo).log10()))
        })
    };
    let (io_absolute, io_decades) = measure(&curves[0]);
    let (ifo_absolute, ifo_decades) = measure(&curves[1]);
    Ok(FamilySpread {
        figure: family.id.into(),
        varied: family.description(),
        varied_parameter: family.varied,
        band,
        io_absolute,
        ifo_absolute,
        io_decades,
        ifo_decades,
    })
}

/// The orders of the Bode deviation table: Fig. 8's and Fig. 9's, both objects at both.
pub const BODE_MUS: [f64; 2] = [FREQUENCY_MU, FIG9_MU];

fn bode_deviations() -> Result<Vec<BodeDeviation>> {
    let grid = figure_grid();
    let p = frequency_params(FREQUENCY_A0, FREQUENCY_OMEGA_O);
    let mut out = Vec::new();
    for c in [Controller::Iadrc, Controller::Ifadrc] {
        for mu in BODE_MUS {
            let r = response(c, Object::Compensated, mu, &p, &grid)?;
            let max_db = grid
                .iter()
                .zip(&r.magnitude_db)
                .fold(0.0f64, |m, (w, db)| m.max((db + 20.0 * w.log10()).abs()));
            let max_deg = r.phase_deg.iter().fold(0.0f64, |m, ph| {
                m.max(((ph + 90.0 + 180.0).rem_euclid(360.0) - 180.0).abs())
            });
            out.push(BodeDeviation {
                controller: c,
                mu,
                max_db,
                max_deg,
            });
        }
    }
    Ok(out)
}

/// Frequencies (rad/s) of the controller-gain table: 1e2, 1e4, the Nyquist frequency of 8 kHz
/// sampling (pi 8000), 1e6.
pub const CONTROLLER_OMEGAS: [f64; 4] = [1e2, 1e4, NYQUIST_8KHZ, 1e6];

fn controller_gains() -> Result<Vec<(Controller, Vec<f64>)>> {
    Controller::ALL
        .iter()
        .map(|&c| {
            let r = response(
                c,
                Object::Feedback,
                0.8,
                &Params::paper(),
                &CONTROLLER_OMEGAS,
            )?;
            Ok((
                c,
                r.magnitude_db
                    .iter()
                    .map(|db| 10f64.powf(db / 20.0))
                    .collect(),
            ))
        })
        .collect()
}
