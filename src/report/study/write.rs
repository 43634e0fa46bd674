//! The study's report: report.md and report.html (the Table 2 figures of every case beside
//! the paper's, the four findings, native against external, every run), the base pressure
//! profiles as a figure, and study.json with every number.

use serde_json::json;

use super::findings::{self, Finding, Verdict};
use super::stats::{self, CaseSummary, Estimate};
use super::{RunRecord, StudyOptions};
use crate::analysis::sandpile::table::{paper_column, PaperColumn};
use crate::report::plot::{self, Series, Style};
use crate::report::{fmt, Report};

fn pm(e: &Estimate, digits: usize, scale: f64) -> String {
    if !e.mean.is_finite() {
        return "-".into();
    }
    if e.err.is_finite() {
        format!("{:.digits$} ± {:.digits$}", scale * e.mean, scale * e.err)
    } else {
        format!("{:.digits$}", scale * e.mean)
    }
}

type Row = (
    &'static str,
    fn(&CaseSummary) -> String,
    fn(&PaperColumn) -> String,
);

const ROWS: [Row; 9] = [
    (
        "Repose angle φ (°)",
        |s| pm(&s.repose_angle_deg, 1, 1.0),
        |p| format!("{:.1}", p.repose_angle_deg),
    ),
    (
        "Final particle number in the sandpile",
        |s| pm(&s.final_particles, 0, 1.0),
        |p| p.final_particles.to_string(),
    ),
    (
        "Normalized dip stress",
        |s| pm(&s.dip_stress, 3, 1.0),
        |p| format!("{}", p.dip_stress),
    ),
    (
        "Normalized peak stress (by γ H_a)",
        |s| pm(&s.peak_stress, 3, 1.0),
        |p| format!("{}", p.peak_stress),
    ),
    (
        "Relative pressure dip (%)",
        |s| pm(&s.relative_pressure_dip, 1, 100.0),
        |p| format!("{:.2}", p.relative_pressure_dip),
    ),
    (
        "Average void ratio",
        |s| pm(&s.average_void_ratio, 3, 1.0),
        |p| format!("{}", p.average_void_ratio),
    ),
    (
        "Fabric anisotropy",
        |s| pm(&s.fabric_anisotropy, 3, 1.0),
        |p| format!("{}", p.fabric_anisotropy),
    ),
    (
        "Gamma shape k; KS p (median)",
        |s| {
            format!(
                "{}; {}",
                pm(&s.gamma_shape, 1, 1.0),
                if s.gamma_ks_p_median.is_finite() {
                    format!("{:.2}", s.gamma_ks_p_median)
                } else {
                    "-".into()
                }
            )
        },
        |_| "-".into(),
    ),
    (
        "Static balance (panel force / weight)",
        |s| pm(&s.static_balance, 4, 1.0),
        |_| "-".into(),
    ),
];

fn column_label(s: &CaseSummary) -> String {
    let c = s.column;
    format!(
        "{} μr={} {}",
        if c.polydisperse { "poly" } else { "mono" },
        c.rolling_friction(),
        if c.wet { "wet" } else { "dry" }
    )
}

/// Rows of Table 2: ours ± error [paper] per case.
fn table2(cases: &[&CaseSummary]) -> (Vec<String>, Vec<Vec<String>>) {
    let mut head = vec!["Sandpile characteristics".to_string()];
    head.extend(cases.iter().map(|s| column_label(s)));
    let mut rows = Vec::new();
    for (name, ours, theirs) in ROWS {
        let mut r = vec![name.to_string()];
        for s in cases {
            let c = s.column;
            let paper =
                paper_column(c.polydisperse, c.rolling_friction(), c.wet).map(|p| theirs(&p));
            r.push(match paper {
                Some(p) if p != "-" => format!("{} [{p}]", ours(s)),
                _ => ours(s),
            });
        }
        rows.push(r);
    }
    let mut seeds = vec!["Seeds analysed / run".to_string()];
    seeds.extend(
        cases
            .iter()
            .map(|s| format!("{} / {}", s.analysed, s.planned)),
    );
    rows.push(seeds);
    (head, rows)
}

fn findings_table(f: &[Finding]) -> (Vec<String>, Vec<Vec<String>>) {
    let head = ["Finding", "Comparison", "This study", "Paper", "Verdict"]
        .map(String::from)
        .to_vec();
    let mut rows = Vec::new();
    for x in f {
        rows.push(vec![
            x.title.clone(),
            "overall".into(),
            String::new(),
            String::new(),
            x.verdict.clone(),
        ]);
        for c in &x.comparisons {
            let ours = match (c.value.is_finite(), c.err.is_finite()) {
                (false, _) => "-".into(),
                (true, true) => format!("{:.1} ± {:.1}", c.value, c.err),
                (true, false) => format!("{:.3}", c.value),
            };
            let paper = if c.paper.is_finite() {
                format!("{:.2}", c.paper)
            } else {
                "-".into()
            };
            let v = match c.verdict {
                Verdict::Contradicts => "contradicts (FAIL)".into(),
                v => v.text().to_string(),
            };
            rows.push(vec![String::new(), c.label.clone(), ours, paper, v]);
        }
    }
    (head, rows)
}

fn cross_code(cases: &[CaseSummary]) -> Option<(Vec<String>, Vec<Vec<String>>)> {
    let head = [
        "Case",
        "repose native (°)",
        "repose external (°)",
        "Δ (°)",
        "final native",
        "final external",
        "Δ (%)",
        "relative dip native − external (%)",
    ]
    .map(String::from)
    .to_vec();
    let mut rows = Vec::new();
    for (n, x) in native_external(cases) {
        let (a, b) = (n.final_particles.mean, x.final_particles.mean);
        let dd = 100.0 * (n.relative_pressure_dip.mean - x.relative_pressure_dip.mean);
        let de = 100.0
            * (n.relative_pressure_dip.err.powi(2) + x.relative_pressure_dip.err.powi(2)).sqrt();
        rows.push(vec![
            column_label(n),
            pm(&n.repose_angle_deg, 1, 1.0),
            pm(&x.repose_angle_deg, 1, 1.0),
            format!("{:.1}", n.repose_angle_deg.mean - x.repose_angle_deg.mean),
            format!("{a:.0}"),
            format!("{b:.0}"),
            format!("{:.1}", 100.0 * (a - b) / b),
            format!("{dd:.1} ± {de:.1}"),
        ]);
    }
    (!rows.is_empty()).then_some((head, rows))
}

fn runs_table(runs: &[RunRecord]) -> (Vec<String>, Vec<Vec<String>>) {
    let head = [
        "Mode",
        "Case",
        "Seed",
        "Status",
        "Ended by",
        "t (s)",
        "Wall (s)",
        "Final",
        "φ (°)",
        "Rel. dip (%)",
        "Balance",
    ]
    .map(String::from)
    .to_vec();
    let rows = runs
        .iter()
        .map(|r| {
            let v = |k: &str| {
                r.sandpile
                    .as_ref()
                    .and_then(|s| s[k].as_f64())
                    .unwrap_or(f64::NAN)
            };
            let bal = r
                .sandpile
                .as_ref()
                .and_then(|s| s["static_balance"]["ratio"].as_f64())
                .unwrap_or(f64::NAN);
            let status = match &r.error_message {
                _ if r.status == "pending" => "not run".to_string(),
                Some(e) if r.status == "failed" => format!("FAILED: {e}"),
                Some(e) => format!("{}: {e}", r.status),
                None => r.status.clone(),
            };
            vec![
                r.mode.clone(),
                r.case.clone(),
                r.seed.to_string(),
                status,
                r.ended_by.clone().unwrap_or_default(),
                fmt(r.simulated_time),
                fmt(r.wall_seconds),
                format!("{:.0}", v("final_particles")),
                format!("{:.1}", v("repose_angle_deg")),
                format!(
                    "{:.1} ± {:.1}",
                    100.0 * v("relative_pressure_dip"),
                    100.0 * v("relative_pressure_dip_err")
                ),
                format!("{bal:.4}"),
            ]
        })
        .collect();
    (head, rows)
}

fn profile_plot(cases: &[&CaseSummary], poly: bool, mode: &str) -> Option<String> {
    let series: Vec<Series> = cases
        .iter()
        .filter(|s| s.column.polydisperse == poly && !s.profile.is_empty())
        .map(|s| Series {
            name: column_label(s),
            points: s.profile.iter().map(|p| (p.0, p.1)).collect(),
            style: if s.column.wet {
                Style::Dashed
            } else {
                Style::Line
            },
            colour: Some(usize::from(s.column.rolling) + 2 * usize::from(s.column.wet)),
        })
        .collect();
    if series.is_empty() {
        return None;
    }
    let title = format!(
        "Base pressure, {} ({mode}; seed means; cf. the paper's Fig. 7{})",
        if poly { "polydisperse" } else { "monosized" },
        if poly { "b" } else { "a" }
    );
    plot::lines(&title, "r / R", "σ / (γ H_a)", &series).ok()
}

pub fn write(o: &StudyOptions, runs: &[RunRecord]) -> std::io::Result<()> {
    let mut cases = Vec::new();
    for mode in o.modes() {
        for c in &o.cases {
            cases.push(stats::summarise(runs, mode, *c));
        }
    }
    let mut tables = Vec::new();
    let mut plots = Vec::new();
    let mut found = Vec::new();
    for mode in o.modes() {
        let mine: Vec<&CaseSummary> = cases.iter().filter(|s| s.mode == mode).collect();
        let (h, r) = table2(&mine);
        tables.push((
            format!("Table 2, {mode}: this study ± error [the paper]"),
            h,
            r,
        ));
        let owned: Vec<CaseSummary> = mine.iter().map(|s| (*s).clone()).collect();
        let f = findings::check(&owned);
        let (h, r) = findings_table(&f);
        tables.push((format!("The paper's four findings, {mode}"), h, r));
        found.push((mode, f));
        for poly in [false, true] {
            if let Some(svg) = profile_plot(&mine, poly, mode) {
                let stem = format!(
                    "fig7_{mode}_{}",
                    if poly { "polydisperse" } else { "monosized" }
                );
                plots.push((
                    stem,
                    format!("Seed-mean base pressure profiles ({mode}); dashed: wet"),
                    svg,
                ));
            }
        }
    }
    if let Some((h, r)) = cross_code(&cases) {
        tables.push(("Native against external".into(), h, r));
    }
    let (h, r) = runs_table(runs);
    tables.push(("Runs".into(), h, r));
    let intro = intro(o);
    let report = Report {
        title: format!("bridge study sandpile: {}", o.base()),
        verdict: verdict(&found, &cases),
        intro,
        tables,
        plots,
    };
    report.write(&o.out)?;
    let j = json!({
        "base": o.base(),
        "modes": o.modes(),
        "seeds": o.seeds,
        "cases": o.cases.iter().map(|c| c.suffix()).collect::<Vec<_>>(),
        "set": o.sets,
        "resolve_sigmas": findings::RESOLVE_SIGMAS,
        "summaries": cases,
        "findings": found.iter().map(|(m, f)| json!({"mode": m, "findings": f})).collect::<Vec<_>>(),
        "runs": runs,
    });
    crate::output::write_atomic(
        &o.out.join("study.json"),
        serde_json::to_string_pretty(&j).expect("json").as_bytes(),
    )
}

/// The report's introduction: what ran, how errors combine, when a finding is resolved.
fn intro(o: &StudyOptions) -> Vec<String> {
    let seeds: Vec<String> = o.seeds.iter().map(u64::to_string).collect();
    vec![
        format!(
            "The built-in {} variants, one per column of the paper's Table 2, seeds {} (pour.seed), modes {}{}.",
            o.base(),
            seeds.join(", "),
            o.modes().join(", "),
            if o.sets.is_empty() {
                String::new()
            } else {
                format!(", with --set {}", o.sets.join(" --set "))
            }
        ),
        "Each value is the mean over the seeds; its error is the larger of the runs' own sampling errors combined (√Σσ²/n: the ring pressures' contact statistics, the repose fit, σ_e/√N for the void ratio, the isotropic floor 7.5/√N_c for the anisotropy) and the seed scatter s/√n. Dip, peak and relative dip come from the seed-mean ring profile. Definitions: docs/sandpile.md.".into(),
        format!(
            "A finding's difference agrees when it has the paper's sign and exceeds {} combined standard errors, contradicts when it has the other sign and exceeds them, and is not resolved otherwise: within the errors is not a contradiction. More seeds shrink the errors by √n.",
            findings::RESOLVE_SIGMAS
        ),
    ]
}

/// The report's first lines: each finding's verdict per mode, and the cross-code repose
/// angles and counts where both modes ran.
fn verdict(found: &[(&str, Vec<findings::Finding>)], cases: &[CaseSummary]) -> Vec<String> {
    let mut v: Vec<String> = found
        .iter()
        .flat_map(|(mode, f)| {
            f.iter()
                .map(move |x| format!("{mode}: {}: {}.", x.title, x.verdict))
        })
        .collect();
    for (n, x) in native_external(cases) {
        v.push(format!(
            "{}: repose angle native {:.1}° against external {:.1}° ({:+.1}°), final particles {:.0} against {:.0} ({:+.1}%).",
            column_label(n),
            n.repose_angle_deg.mean,
            x.repose_angle_deg.mean,
            n.repose_angle_deg.mean - x.repose_angle_deg.mean,
            n.final_particles.mean,
            x.final_particles.mean,
            100.0 * (n.final_particles.mean - x.final_particles.mean) / x.final_particles.mean
        ));
    }
    v
}

/// The (native, external) summaries of each case that ran in both modes.
fn native_external(cases: &[CaseSummary]) -> impl Iterator<Item = (&CaseSummary, &CaseSummary)> {
    cases.iter().filter(|s| s.mode == "native").filter_map(|n| {
        cases
            .iter()
            .find(|s| s.mode == "external" && s.column == n.column)
            .map(|x| (n, x))
    })
}
