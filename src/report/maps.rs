//! The sweep specs of `analysis/` as maps, and the critical boundaries.

use super::{prefixed, ReportOptions};
use crate::analysis::stability::{analyze, Verdict};
use crate::error::{Error, Result};
use crate::model::Controller;
use crate::output::figures::FigureFiles;
use crate::output::sweep_dir;
use crate::sweep::{
    boundaries, Axis, Base, Crossing, Param, RunOptions, Spacing, SweepSpec, SweepTable,
};
use serde::Serialize;
use std::path::PathBuf;

/// A sweep spec's result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapSummary {
    /// Spec file stem.
    pub name: String,
    /// The spec's own description (its leading comment).
    pub description: String,
    /// Axes, in words.
    pub axes: String,
    /// Rows of the table.
    pub rows: u64,
    /// Per controller: (controller, stable, unstable, marginal, min margin, max margin).
    pub per_controller: Vec<MapCounts>,
    /// Figures (paths relative to the report directory).
    pub figures: Vec<FigureFiles>,
    /// The table, a Parquet file (relative path).
    pub csv: String,
}

/// Verdict counts of one controller in a map.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapCounts {
    /// Controller.
    pub controller: Controller,
    /// Stable points.
    pub stable: u64,
    /// Unstable points.
    pub unstable: u64,
    /// Marginal points.
    pub marginal: u64,
    /// Smallest and largest margin (rad).
    pub margin_range: (f64, f64),
}

/// Critical values along one parameter.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BoundaryLine {
    /// Controller.
    pub controller: Controller,
    /// The base point, in words.
    pub at: String,
    /// Parameter varied.
    pub parameter: String,
    /// Range searched.
    pub range: (f64, f64),
    /// Verdict changes found.
    pub crossings: Vec<Crossing>,
    /// The verdict at the start of the range (the verdict everywhere when there is no crossing).
    pub verdict_at_start: Verdict,
}

fn resample(axis: &Axis, n: usize) -> Axis {
    let spacing = match &axis.spacing {
        Spacing::Lin(a, b, _) => Spacing::Lin(*a, *b, n),
        Spacing::Log(a, b, _) => Spacing::Log(*a, *b, n),
        Spacing::Values(v) => Spacing::Values(
            (0..n.min(v.len()))
                .map(|k| v[k * (v.len() - 1) / (n.min(v.len()) - 1).max(1)])
                .collect(),
        ),
    };
    Axis {
        param: axis.param,
        spacing,
    }
}

fn spec_description(text: &str) -> String {
    text.lines()
        .take_while(|l| l.starts_with('#'))
        .map(|l| l.trim_start_matches('#').trim())
        .filter(|l| !l.starts_with("Run:") && !l.starts_with("cargo "))
        .collect::<Vec<_>>()
        .join(" ")
}

fn describe_axis(a: &Axis) -> String {
    match &a.spacing {
        Spacing::Lin(x, y, n) => format!("{} lin {x}..{y} ({n} points)", a.param.name()),
        Spacing::Log(x, y, n) => format!("{} log {x}..{y} ({n} points)", a.param.name()),
        Spacing::Values(v) => format!("{} in {v:?}", a.param.name()),
    }
}

/// A sweep spec read from `analysis/`: file stem, text, parsed (and resampled) spec.
pub(super) struct LoadedSpec {
    name: String,
    text: String,
    spec: SweepSpec,
}

/// The paper's sweep specs (`analysis/*.toml`), compiled in: `foadrc report` runs them from
/// any directory; `--analysis DIR` runs another set.
pub const BUNDLED_SPECS: [(&str, &str); 3] = [
    ("gain_map", include_str!("../../analysis/gain_map.toml")),
    ("order_map", include_str!("../../analysis/order_map.toml")),
    (
        "unstable_plant_b_map",
        include_str!("../../analysis/unstable_plant_b_map.toml"),
    ),
];

/// Read and check every spec before any work starts, so a bad file fails the run at once.
pub(super) fn load_specs(opts: &ReportOptions) -> Result<Vec<LoadedSpec>> {
    let sources: Vec<(String, String, String)> = match &opts.analysis_dir {
        None => BUNDLED_SPECS
            .iter()
            .map(|(name, text)| {
                let file = format!("analysis/{name}.toml (bundled)");
                (name.to_string(), file, text.to_string())
            })
            .collect(),
        Some(dir) => {
            let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
                .map_err(|e| Error::io(dir, e))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "toml"))
                .collect();
            paths.sort();
            let mut out = Vec::new();
            for path in paths {
                let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
                let name = path
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default();
                out.push((name, path.display().to_string(), text));
            }
            out
        }
    };
    let mut out = Vec::new();
    for (name, file, text) in sources {
        let mut spec = SweepSpec::from_toml(&text, &file)?;
        if let Some(n) = opts.map_points {
            spec.axes = spec.axes.iter().map(|a| resample(a, n)).collect();
        }
        spec.validate()?;
        out.push(LoadedSpec { name, text, spec });
    }
    Ok(out)
}

pub(super) fn run_maps(opts: &ReportOptions, specs: Vec<LoadedSpec>) -> Result<Vec<MapSummary>> {
    let mut out = Vec::new();
    for LoadedSpec { name, text, spec } in specs {
        let sweep_dir = opts.out.join("sweeps").join(&name);
        if sweep_dir.exists() {
            // Stale chunks of an earlier, different grid must not mix with this run.
            std::fs::remove_dir_all(&sweep_dir).map_err(|e| Error::io(&sweep_dir, e))?;
        }
        let run = RunOptions {
            out_dir: Some(sweep_dir.clone()),
            progress: opts.progress,
            ..RunOptions::default()
        };
        let (summary, figures) = sweep_dir::run(&spec, &run)?;
        let table = summary
            .table
            .ok_or_else(|| Error::Numerical(format!("sweep {name} did not complete")))?;
        // The parts are the checkpoint of the run: one compacted file replaces them.
        crate::sweep::compact(&sweep_dir)?;
        out.push(MapSummary {
            description: spec_description(&text),
            axes: spec
                .axes
                .iter()
                .map(describe_axis)
                .collect::<Vec<_>>()
                .join(" x "),
            rows: summary.total_rows,
            per_controller: map_counts(&spec, &table)?,
            figures: prefixed(figures, &format!("sweeps/{name}"))
                .into_iter()
                .map(|f| FigureFiles {
                    id: format!("{name}/{}", f.id),
                    csv: format!("sweeps/{name}/sweep.parquet"),
                    ..f
                })
                .collect(),
            csv: format!("sweeps/{name}/sweep.parquet"),
            name,
        });
    }
    Ok(out)
}

fn map_counts(spec: &SweepSpec, table: &SweepTable) -> Result<Vec<MapCounts>> {
    let (Ok(controllers), Ok(verdicts)) = (table.controllers(), table.texts("verdict")) else {
        return Ok(Vec::new());
    };
    let margins = table.floats("margin").ok();
    let mut counts: Vec<MapCounts> = spec
        .controllers
        .iter()
        .map(|&c| MapCounts {
            controller: c,
            stable: 0,
            unstable: 0,
            marginal: 0,
            margin_range: (f64::INFINITY, f64::NEG_INFINITY),
        })
        .collect();
    for (i, controller) in controllers.iter().enumerate() {
        let Some(c) = counts.iter_mut().find(|c| c.controller == *controller) else {
            continue;
        };
        match verdicts[i].as_ref() {
            "stable" => c.stable += 1,
            "unstable" => c.unstable += 1,
            _ => c.marginal += 1,
        }
        if let Some(m) = margins.and_then(|m| m[i]) {
            c.margin_range = (c.margin_range.0.min(m), c.margin_range.1.max(m));
        }
    }
    Ok(counts)
}

pub(super) fn boundary_lines(samples: usize) -> Result<Vec<BoundaryLine>> {
    let paper = Base::default();
    let unstable = Base {
        a0: -10.0,
        omega_o: 20.0,
        ..Base::default()
    };
    let lines: [(&str, Base, Param, f64, f64); 5] = [
        (
            "paper plant, omega_o = 400",
            paper.clone(),
            Param::K,
            1e-2,
            1e6,
        ),
        (
            "paper plant, K = 150",
            paper.clone(),
            Param::OmegaO,
            1e-1,
            1e6,
        ),
        ("paper gains, mu = 0.8", paper, Param::A0, -1000.0, 1000.0),
        (
            "1/(s^0.8 - 10), K = 150, omega_o = 20",
            unstable.clone(),
            Param::B,
            0.1,
            100.0,
        ),
        (
            "1/(s^mu - 10), K = 150, omega_o = 20, b = 1",
            unstable,
            Param::Mu,
            0.05,
            0.95,
        ),
    ];
    let mut out = Vec::new();
    for (at, base, param, from, to) in lines {
        let mut start = base.clone();
        start.set(param, from);
        let (order, params) = start.resolve()?;
        for c in Controller::ALL {
            out.push(BoundaryLine {
                controller: c,
                at: at.into(),
                parameter: param.name().into(),
                range: (from, to),
                crossings: boundaries(c, &base, param, from, to, samples)?,
                verdict_at_start: analyze(c, order, &params)?.verdict,
            });
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bundled_specs_are_the_repository_s_and_parse() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("analysis");
        for (name, text) in BUNDLED_SPECS {
            let on_disk = std::fs::read_to_string(dir.join(format!("{name}.toml"))).unwrap();
            assert_eq!(on_disk, text, "{name}");
        }
        let mut files: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".toml"))
            .collect();
        files.sort();
        let bundled: Vec<String> = BUNDLED_SPECS
            .iter()
            .map(|(n, _)| format!("{n}.toml"))
            .collect();
        assert_eq!(
            files, bundled,
            "a spec in analysis/ that the binary does not bundle"
        );
        let opts = ReportOptions::new("unused");
        assert_eq!(load_specs(&opts).unwrap().len(), 3);
    }
}
