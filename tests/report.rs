//! The main job end to end: `foadrc report` on a reduced grid. Every figure and table the
//! README names exists, the numbers in it are the library's, and a second run gives the same bytes.

use foadrc::analysis::frequency::{mismatch, Target};
use foadrc::analysis::simulate::{simulate, SimConfig};
use foadrc::analysis::stability::analyze;
use foadrc::paper::audit;
use foadrc::report::{build, ClaimStatus, Report, ReportOptions};
use foadrc::sweep::{self, Axis, Base, Param, RunOptions, Spacing, SweepSpec};
use foadrc::{Controller, Order, Params};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

const MAP_POINTS: usize = 8;
const BOUNDARY_SAMPLES: usize = 40;

fn options(out: PathBuf) -> ReportOptions {
    let mut opts = ReportOptions::new(out);
    opts.analysis_dir = Some(Path::new(env!("CARGO_MANIFEST_DIR")).join("analysis"));
    opts.map_points = Some(MAP_POINTS);
    opts.boundary_samples = BOUNDARY_SAMPLES;
    opts
}

fn out_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("foadrc-report-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// One reduced report shared by the tests of this file.
fn report() -> &'static (PathBuf, Report) {
    static REPORT: OnceLock<(PathBuf, Report)> = OnceLock::new();
    REPORT.get_or_init(|| {
        let dir = out_dir("a");
        let report = build(&options(dir.clone())).expect("report builds");
        (dir, report)
    })
}

fn readme(dir: &Path) -> String {
    std::fs::read_to_string(dir.join("README.md")).expect("README.md written")
}

/// Targets of Markdown links and images: `](target)`.
fn link_targets(md: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = md;
    while let Some(i) = rest.find("](") {
        rest = &rest[i + 2..];
        if let Some(j) = rest.find(')') {
            out.push(rest[..j].to_string());
            rest = &rest[j..];
        }
    }
    out
}

#[test]
fn every_linked_file_exists_and_every_figure_is_shown() {
    let (dir, report) = report();
    let md = readme(dir);
    let targets = link_targets(&md);
    assert!(targets.len() > 50, "{} links", targets.len());
    for t in &targets {
        let path = dir.join(t);
        let meta = std::fs::metadata(&path).unwrap_or_else(|_| panic!("{t} is linked but missing"));
        assert!(meta.len() > 100, "{t} is (nearly) empty");
    }
    // Every figure of the paper, the root plot and the maps, each with its three files.
    let ids: Vec<&str> = report.figures.iter().map(|f| f.id.as_str()).collect();
    for id in [
        "fig4",
        "fig5",
        "fig6",
        "fig7",
        "fig8",
        "fig9",
        "controller_gain",
        "fig10",
        "fig10_locus",
        "fig11",
        "fig11_cfe5",
        "fig12",
        "fig13",
        "fig14",
    ] {
        assert!(ids.contains(&id), "{id} missing from the report");
    }
    for f in &report.figures {
        for file in [&f.png, &f.svg, &f.csv] {
            assert!(
                targets.contains(file),
                "{file} of {} not linked from README.md",
                f.id
            );
        }
        let png = std::fs::read(dir.join(&f.png)).unwrap();
        assert_eq!(&png[1..4], b"PNG", "{} is a PNG", f.png);
        let svg = std::fs::read_to_string(dir.join(&f.svg)).unwrap();
        assert!(svg.contains("<svg"), "{} is an SVG", f.svg);
    }
    // The maps: one per controller plus the boundary overlay for each spec in analysis/.
    let specs = std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("analysis"))
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "toml")
        })
        .count();
    assert_eq!(report.maps.len(), specs);
    for m in &report.maps {
        assert_eq!(m.figures.len(), 4, "{}", m.name);
        assert!(md.contains(&format!("### {}", m.name)));
    }
    // Every section and table heading.
    for heading in [
        "## Summary: the paper's claims",
        "## 1. Characteristic polynomials (eq. 15)",
        "## 2. Roots at the paper's parameters (Fig. 10)",
        "## 3. Frequency analysis (Fig. 4-9)",
        "## 4. Audit of the printed formulas",
        "## 5. Step responses (Fig. 11-14)",
        "## 6. Stability maps and critical boundaries",
        "### Critical values along one parameter",
        "### 7.1 The simulated plant against exact step responses",
        "### 7.2 Sampled loops against the continuous closed loop",
        "### 7.3 Stability verdict against simulated behaviour",
        "### 7.4 Theorem 1 on a grid",
        "### 7.5 Root counts: eigenvalues against the argument principle",
        "### 7.6 Where the sampled loops stop working",
        "### 7.7 On the target at 8 kHz",
    ] {
        assert!(md.contains(heading), "missing: {heading}");
    }
    // report.json is the same report.
    let json = std::fs::read_to_string(dir.join("report.json")).unwrap();
    assert!(
        json == serde_json::to_string_pretty(report).unwrap() + "\n",
        "report.json is not the returned report"
    );
}

#[test]
fn claims_have_statuses_and_evidence_in_the_summary() {
    let (dir, report) = report();
    let md = readme(dir);
    assert!(report.claims.len() >= 15);
    for c in &report.claims {
        let line = md
            .lines()
            .find(|l| l.starts_with(&format!("| {} |", c.id)))
            .unwrap_or_else(|| panic!("claim {} has no summary line", c.id));
        let status = match c.status {
            ClaimStatus::Confirmed => "**confirmed**",
            ClaimStatus::Contradicted => "**contradicted**",
            ClaimStatus::NotDecidable => "**not decidable**",
        };
        assert!(line.contains(status), "{line}");
        assert!(c.evidence.len() > 30, "{} has no real evidence", c.id);
    }
    // The statuses follow from the numbers: spot-check the rules against the data.
    let status_of = |needle: &str| {
        report
            .claims
            .iter()
            .find(|c| c.statement.contains(needle) || c.source.contains(needle))
            .unwrap_or_else(|| panic!("no claim about {needle}"))
            .status
    };
    assert_eq!(status_of("eq. 15"), ClaimStatus::Confirmed);
    assert_eq!(status_of("eq. 17"), ClaimStatus::Contradicted);
    assert_eq!(status_of("eq. 22-23"), ClaimStatus::Contradicted);
    assert_eq!(status_of("eq. 24-25"), ClaimStatus::Contradicted);
    assert_eq!(status_of("Fig. 10"), ClaimStatus::Confirmed);
    assert_eq!(
        status_of("Fig. 4"),
        if report.mse_min_ratio.0 > 1.0 {
            ClaimStatus::Confirmed
        } else {
            ClaimStatus::Contradicted
        }
    );
}

#[test]
fn numbers_in_the_report_are_the_librarys() {
    let (dir, report) = report();
    let md = readme(dir);
    // Roots and margins at the paper's parameters.
    for s in &report.paper_roots {
        let fresh = analyze(s.controller, Order::parse("0.8").unwrap(), &Params::paper()).unwrap();
        assert_eq!(s.verdict, fresh.verdict);
        assert_eq!(s.margin, fresh.margin);
        assert_eq!(s.degree, fresh.degree);
        let shown = format!("{:+.6}", fresh.margin.unwrap());
        assert!(md.contains(&shown), "margin {shown} not in README.md");
    }
    // Fig. 10's data: the roots of each loop at the paper's parameters, and the locus at K = 1.
    let fig10 = std::fs::read_to_string(dir.join("figures/fig10.csv")).unwrap();
    let locus = std::fs::read_to_string(dir.join("figures/fig10_locus.csv")).unwrap();
    for c in Controller::ALL {
        let order = Order::parse("0.8").unwrap();
        let fresh = analyze(c, order, &Params::paper()).unwrap();
        let rows: Vec<Vec<f64>> = fig10
            .lines()
            .skip(1)
            .filter(|l| l.starts_with(&format!("{},", c.name())))
            .map(|l| l.split(',').skip(1).map(|x| x.parse().unwrap()).collect())
            .collect();
        assert_eq!(rows.len(), fresh.roots.len());
        for (row, root) in rows.iter().zip(&fresh.roots) {
            assert_eq!((row[0], row[1], row[2]), (root.re, root.im, root.abs_arg));
            assert_eq!(row[3], root.abs_arg - fresh.threshold);
        }
        let mut p1 = Params::paper();
        p1.k = 1.0;
        let at_one = analyze(c, order, &p1).unwrap();
        let first: Vec<(f64, f64)> = locus
            .lines()
            .skip(1)
            .filter(|l| l.starts_with(&format!("{},1,", c.name())))
            .map(|l| {
                let f: Vec<f64> = l.split(',').skip(2).map(|x| x.parse().unwrap()).collect();
                (f[0], f[1])
            })
            .collect();
        let expected: Vec<(f64, f64)> = at_one.roots.iter().map(|r| (r.re, r.im)).collect();
        assert_eq!(first, expected, "{c}: locus at K = 1");
    }
    // The audit.
    assert_eq!(report.audit, audit::run());
    for row in &report.audit {
        assert!(md.contains(&format!("{:.2e}", row.max_rel_diff)));
    }
    // Fig. 4 numbers.
    let p = Params::with_omega_o(10.0, 1.0, 1.0, 150.0, 1600.0);
    for point in &report.mse_points {
        let io = mismatch(
            Controller::Iadrc,
            0.6,
            &p,
            &[point.omega],
            Target::Integrator,
        )
        .unwrap();
        let ifo = mismatch(
            Controller::Ifadrc,
            0.6,
            &p,
            &[point.omega],
            Target::Integrator,
        )
        .unwrap();
        assert_eq!(point.e_io, io.mse[0]);
        assert_eq!(point.e_ifo, ifo.mse[0]);
        assert!(md.contains(&format!("{:.3e}", io.mse[0])));
    }
    // Fig. 11 metrics against a fresh simulation.
    for c in Controller::ALL {
        let fresh = simulate(&SimConfig::paper(c)).unwrap();
        let row = report
            .step_metrics
            .iter()
            .find(|m| m.figure == "fig11" && m.label.ends_with(&c.name().to_uppercase()))
            .unwrap();
        assert_eq!(row.metrics, fresh.metrics);
        if let Some(t) = fresh.metrics.settling_time {
            assert!(md.contains(&format!("{:.3}", t * 1e3)));
        }
    }
    // Maps: the written table is the library's sweep of the same (reduced) spec, and the counts
    // shown are the table's.
    let spec_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("analysis/gain_map.toml");
    let mut spec =
        SweepSpec::from_toml(&std::fs::read_to_string(&spec_path).unwrap(), "gain_map").unwrap();
    spec.axes = spec
        .axes
        .iter()
        .map(|a| Axis {
            param: a.param,
            spacing: match a.spacing {
                Spacing::Log(lo, hi, _) => Spacing::Log(lo, hi, MAP_POINTS),
                Spacing::Lin(lo, hi, _) => Spacing::Lin(lo, hi, MAP_POINTS),
                ref v => v.clone(),
            },
        })
        .collect();
    let fresh = sweep::run(&spec, &RunOptions::default())
        .unwrap()
        .csv
        .unwrap();
    // The report keeps the sweep as one compacted Parquet file: the same rows.
    let written = sweep::read_table(&dir.join("sweeps/gain_map")).unwrap();
    assert_eq!(written.to_csv(), fresh);
    let map = report.maps.iter().find(|m| m.name == "gain_map").unwrap();
    let mut counts: BTreeMap<String, u64> = BTreeMap::new();
    let header: Vec<&str> = fresh.lines().next().unwrap().split(',').collect();
    let verdict = header.iter().position(|h| *h == "verdict").unwrap();
    for line in fresh.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        if f[verdict] == "stable" {
            *counts.entry(f[1].to_string()).or_default() += 1;
        }
    }
    for c in &map.per_controller {
        assert_eq!(
            c.stable,
            counts.get(c.controller.name()).copied().unwrap_or(0)
        );
    }
    // A critical boundary against a fresh bisection.
    let line = report
        .boundaries
        .iter()
        .find(|b| b.controller == Controller::Ifadrc && b.parameter == "b")
        .unwrap();
    let base = Base {
        a0: -10.0,
        omega_o: 20.0,
        ..Base::default()
    };
    let fresh = sweep::boundaries(
        Controller::Ifadrc,
        &base,
        Param::B,
        0.1,
        100.0,
        BOUNDARY_SAMPLES,
    )
    .unwrap();
    assert_eq!(line.crossings, fresh);
    assert!(!fresh.is_empty());
    // Printed with the digits its bracket resolves (~1e-9 relative here: 10 significant).
    let digits = fresh[0].digits() as i32;
    assert!(digits >= 9, "{digits}");
    let shown = foadrc::format::number(foadrc::output::plot::round_significant(
        fresh[0].critical,
        digits,
    ));
    assert!(md.contains(&shown), "{shown}");
    // The sampled limit of the IFADRC at 8 kHz against a fresh search with the report's settings.
    let shown = report
        .sampled_limits
        .iter()
        .find(|l| l.controller == Controller::Ifadrc && l.fs == 8000.0)
        .unwrap();
    let mut cfg = SimConfig::paper(Controller::Ifadrc);
    cfg.t_end = 1.0;
    let fresh =
        foadrc::analysis::simulate::sampled_omega_o_limit(&cfg, (100.0, 10_000.0), 21, 8).unwrap();
    assert_eq!(shown, &fresh);
    assert!(md.contains(&format!("{:.1}", fresh.first_bad.unwrap())));
    // Section 7.7: every exported controller's row against a fresh certified search, and the
    // CFE-5 finding (the sampled IFADRC certified unstable at the paper's design, one pole out).
    use foadrc::analysis::sampled::{certified_limit, Implementation, LimitParameter};
    use foadrc::report::TARGET_LIMIT_SEARCH;
    assert_eq!(report.target.len(), 7); // IADRC once, FADRC and IFADRC with three methods each
    let (lo, hi, points, tol) = TARGET_LIMIT_SEARCH;
    for row in &report.target {
        let mut cfg = SimConfig::paper(row.controller);
        cfg.method = row.method;
        let imp = Implementation::Exported {
            memory: None,
            precision: foadrc::output::export::Precision::F64,
        };
        let fresh =
            certified_limit(&cfg, imp, LimitParameter::OmegaO, (lo, hi), points, tol).unwrap();
        assert_eq!(row.limit, fresh, "{:?} {:?}", row.controller, row.method);
        let w = fresh.last_stable.unwrap();
        assert!(md.contains(&format!("{w:.2}")), "{w}");
    }
    let cfe = report
        .target
        .iter()
        .find(|t| t.controller == Controller::Ifadrc && t.method_name.starts_with("CFE"))
        .unwrap();
    assert_eq!(
        (cfe.verdict.to_string(), cfe.unstable_count),
        ("unstable".into(), Some(1))
    );
    assert!(md.contains("The CFE-5 finding of Section 5 (claim C18), restated with the verdict"));
    // The verification tables pass their own tolerances.
    assert!(report.plant_checks.iter().all(|c| c.passes));
    assert!(report.behaviour.iter().all(|b| b.agrees));
    assert!(report.count_check.disagree.is_empty());
    assert_eq!(report.observer_grid.unstable, 0);
}

#[test]
fn a_second_run_gives_the_same_bytes() {
    let (dir, _) = report();
    let again = out_dir("b");
    // What a killed earlier report left in the same directory (a figure, report.json): the
    // rerun must remove it, so the file lists below compare equal.
    std::fs::create_dir_all(again.join("figures")).unwrap();
    for name in [
        ".report.json.tmp4242",
        "figures/.fig4.png.tmp77.png",
        "figures/.fig4.csv.tmp77",
    ] {
        std::fs::write(again.join(name), "half").unwrap();
    }
    build(&options(again.clone())).unwrap();
    let mut files = Vec::new();
    fn walk(root: &Path, rel: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(root.join(rel)).unwrap() {
            let e = e.unwrap();
            let r = rel.join(e.file_name());
            if e.file_type().unwrap().is_dir() {
                walk(root, &r, out);
            } else {
                out.push(r);
            }
        }
    }
    walk(dir, Path::new(""), &mut files);
    let mut files_b = Vec::new();
    walk(&again, Path::new(""), &mut files_b);
    files.sort();
    files_b.sort();
    assert_eq!(files, files_b);
    for f in &files {
        assert!(
            std::fs::read(dir.join(f)).unwrap() == std::fs::read(again.join(f)).unwrap(),
            "{} differs between runs",
            f.display()
        );
    }
    let _ = std::fs::remove_dir_all(&again);
}

#[test]
fn bad_report_options_are_errors() {
    let mut opts = options(out_dir("bad"));
    opts.map_points = Some(1);
    let e = build(&opts).unwrap_err().to_string();
    assert!(
        e.contains("map_points") && e.contains("2 <= map_points"),
        "{e}"
    );
    let mut opts = options(out_dir("bad2"));
    opts.analysis_dir = Some(PathBuf::from("/nonexistent/analysis"));
    let e = build(&opts).unwrap_err().to_string();
    assert!(e.contains("/nonexistent/analysis"), "{e}");
}

/// Section 5.2: every loop's largest proven box is the library's, the box at `r` is proven by
/// a fresh call and the box just beyond is not, and the table shows it.
#[test]
fn the_proven_boxes_are_fresh_proofs() {
    use foadrc::analysis::robust::{RobustOptions, RobustVerdict};
    let (dir, report) = report();
    let md = readme(dir);
    assert!(md.contains("### 5.2 Proven over a range"));
    assert_eq!(report.proven_boxes.len(), 6);
    for row in &report.proven_boxes {
        let r = row.r.expect("the paper's point is proven");
        assert!(r > 0.0, "{row:?}");
        // The proven box, proven again; a box 1 % larger is not proven.
        let lp = foadrc::analysis::robust::RobustLoop {
            controller: row.controller,
            order: Order::parse("0.8").unwrap(),
            params: Params::paper(),
            plant: foadrc::model::plant::PlantTemplate::parse(if row.family == "plant order" {
                "b0/(s^alpha + a0)"
            } else {
                "b0/(s^mu + a0)"
            })
            .unwrap(),
            values: if row.family == "plant order" {
                [("alpha".to_string(), 0.8)].into()
            } else {
                Default::default()
            },
            delay: 0.0,
            ranges: row.reference.clone(),
            q_max: 100,
        };
        let opts = RobustOptions::default();
        assert_eq!(lp.scaled(r).ranges, row.proven_box);
        assert_eq!(
            lp.scaled(r).prove(&opts).unwrap().verdict,
            RobustVerdict::RobustlyStable
        );
        if !row.capped {
            assert_ne!(
                lp.scaled(r * 1.01).prove(&opts).unwrap().verdict,
                RobustVerdict::RobustlyStable,
                "{row:?}"
            );
        }
        let line = format!(
            "| {} | {} |",
            row.controller.name().to_uppercase(),
            row.family
        );
        let shown = md
            .lines()
            .find(|l| l.starts_with(&line))
            .expect("a table row");
        assert!(shown.contains(&format!("{r:.4}")), "{shown}");
    }
}

/// Section 5.1's sampled figures are fresh certified sampled verdicts, the fourth reading of
/// C21/C22 (C23, C24) follows its stated rule, and the figure of |1 + L| is shown.
#[test]
fn the_sampled_robustness_figures_are_fresh_verdicts_and_their_claims_follow_the_rule() {
    use foadrc::analysis::sampled::{Implementation, SampledLoop};
    use foadrc::analysis::simulate::SimConfig;
    use foadrc::analysis::stability::Verdict;
    let (dir, report) = report();
    let md = readme(dir);
    assert_eq!(report.sampled_robustness.len(), report.robustness.len());
    for (row, cont) in report.sampled_robustness.iter().zip(&report.robustness) {
        assert_eq!(
            (row.controller, row.b0, row.k),
            (cont.controller, cont.b0, cont.k)
        );
        let mut cfg = SimConfig::paper(row.controller);
        cfg.params = Params::with_omega_o(10.0, row.b0, 1.0, row.k, 400.0);
        let v = SampledLoop::new(&cfg, Implementation::Simulated)
            .unwrap()
            .verdict();
        assert_eq!(row.verdict, v.verdict);
        assert!(row.certified && v.certified);
        assert_eq!(row.ms, v.ms);
        assert_eq!(row.omega_ms, v.omega_ms);
        assert_eq!(row.gain_margin_db, v.gain_margin_db);
        assert_eq!(row.phase_margin_deg, v.phase_margin_deg);
        assert_eq!(row.delay_margin, v.delay_margin);
        assert!(
            md.contains(&format!("| {:.4} |", row.ms)),
            "Ms {} shown",
            row.ms
        );
    }
    // The numbers at the paper's design (Ms 1.426 / 1.219 / 1.878).
    let paper = |c: Controller| {
        report
            .sampled_robustness
            .iter()
            .find(|r| r.controller == c && r.reading.is_none())
            .unwrap()
    };
    assert!((paper(Controller::Iadrc).ms - 1.426).abs() < 1e-3);
    assert!((paper(Controller::Fadrc).ms - 1.219).abs() < 1e-3);
    assert!((paper(Controller::Ifadrc).ms - 1.878).abs() < 1e-3);
    // The rule, recomputed from the rows (an unstable row counts as Ms infinite, margins 0).
    let worst = |c: Controller| {
        report
            .sampled_robustness
            .iter()
            .filter(|r| r.controller == c)
            .fold((0.0f64, f64::INFINITY, f64::INFINITY), |(ms, pm, dm), r| {
                assert_eq!(r.verdict, Verdict::Stable);
                (
                    ms.max(r.ms),
                    pm.min(r.phase_margin_deg.unwrap_or(f64::INFINITY)),
                    dm.min(r.delay_margin.unwrap_or(f64::INFINITY)),
                )
            })
    };
    let [io, fo, ifo] = Controller::ALL.map(worst);
    let better = |a: (f64, f64, f64), b: (f64, f64, f64)| [a.0 < b.0, a.1 > b.1, a.2 > b.2];
    let n = |v: [bool; 3]| v.iter().filter(|&&x| x).count();
    let iadrc_worst = (0..3)
        .filter(|&k| better(fo, io)[k] && better(ifo, io)[k])
        .count();
    let iadrc_best = (0..3)
        .filter(|&k| better(io, fo)[k] && better(io, ifo)[k])
        .count();
    let c23 = if iadrc_worst == 3 {
        "confirmed"
    } else if iadrc_best >= 2 {
        "contradicted"
    } else {
        "not_decidable"
    };
    let c24 = match n(better(ifo, io)) {
        3 => "confirmed",
        0 => "contradicted",
        _ => "not_decidable",
    };
    let status = |id: &str| {
        let c = report.claims.iter().find(|c| c.id == id).unwrap();
        assert!(
            c.source.contains("sampled robustness figures"),
            "{}",
            c.source
        );
        serde_json::to_value(c.status)
            .unwrap()
            .as_str()
            .unwrap()
            .to_string()
    };
    assert_eq!(status("C23"), c23);
    assert_eq!(status("C24"), c24);
    assert!(md.contains("![sampled_return_difference]"));
    assert!(dir.join("figures/sampled_return_difference.csv").exists());
}
