//! What a comparison says in words: the runs' names (mode and folder), the verdict at the
//! top of the report (each tolerance passed or failed, the largest differences), and the
//! full tables grouped by kind of quantity.

use super::super::{fmt, RunDir};
use super::{Diff, ToleranceResult};

/// A run's name: its folder and its mode, e.g. "settling-native (native)".
pub fn run_name(r: &RunDir) -> String {
    let folder = r
        .dir
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_else(|| r.dir.display().to_string());
    let mode = r.summary["mode"].as_str().unwrap_or("?");
    format!("{folder} ({mode})")
}

/// Both runs' names, the whole paths where the short names would be the same.
pub fn run_names(a: &RunDir, b: &RunDir) -> (String, String) {
    let (la, lb) = (run_name(a), run_name(b));
    if la != lb {
        return (la, lb);
    }
    let long = |r: &RunDir| {
        format!(
            "{} ({})",
            r.dir.display(),
            r.summary["mode"].as_str().unwrap_or("?")
        )
    };
    (long(a), long(b))
}

/// The quantity in words, and its unit ("" when it has none).
pub fn words(q: &str) -> (String, &'static str) {
    let parts: Vec<&str> = q.split('.').collect();
    let unit = |f: &str| match f {
        "x" | "y" | "z" => "m",
        "vx" | "vy" | "vz" | "ux" | "uy" | "uz" => "m/s",
        "p" | "p_rgh" => "Pa",
        _ => "",
    };
    match parts.as_slice() {
        ["trace", id, f] => (format!("particle {id}'s {f}"), unit(f)),
        ["probe", name, f] => (format!("the fluid's {f} at probe {name}"), unit(f)),
        ["metric", rest @ ..] => (format!("the metric {}", rest.join(".")), ""),
        ["analytic", "z"] => ("the particle's height z".into(), "m"),
        ["analytic", "vz"] => ("the particle's velocity vz".into(), "m/s"),
        ["analytic", "U"] => ("the degree of consolidation U".into(), ""),
        ["analytic", "terminal_velocity"] => ("the terminal velocity".into(), "m/s"),
        ["analytic", "water_entry_time"] => ("the water entry time".into(), "s"),
        ["analytic", "final_settlement"] => ("the final settlement".into(), "m"),
        ["analytic", "impact_velocity"] => ("the impact speed".into(), "m/s"),
        ["analytic", "rebound_apex"] => ("the rebound apex".into(), "m"),
        ["analytic", "excess_pressure", name] => {
            (format!("the excess pore pressure / p0 at probe {name}"), "")
        }
        ["analytic", "isochrone", rest @ ..] => {
            (format!("the isochrone at {}", rest.join(".")), "")
        }
        ["analytic", rest @ ..] => (format!("the {}", rest.join(".").replace('_', " ")), ""),
        _ => (q.to_string(), ""),
    }
}

fn with_unit(x: f64, unit: &str) -> String {
    if unit.is_empty() {
        fmt(x)
    } else {
        format!("{} {unit}", fmt(x))
    }
}

fn at(d: &Diff) -> String {
    match (d.at, d.axis.as_str()) {
        (Some(x), "Tv") => format!(" at Tv = {}", fmt(x)),
        (Some(x), "z/H") => format!(" at z/H = {}", fmt(x)),
        (Some(x), _) => format!(" at t = {} s", fmt(x)),
        (None, _) => String::new(),
    }
}

/// The verdict: one line per tolerance, a count of how closely the quantities agree, and
/// the three largest relative differences in words.
pub fn verdict(checks: &[ToleranceResult], diffs: &[Diff], la: &str, lb: &str) -> Vec<String> {
    let mut v = Vec::new();
    for c in checks {
        v.push(format!(
            "Tolerance {} <= {} (largest difference over the quantity's scale): {}; the worst is {} at {}.",
            c.quantity,
            fmt(c.max_rel_allowed),
            if c.passed { "passed" } else { "FAILED" },
            c.worst_quantity,
            fmt(c.worst_max_rel)
        ));
    }
    if checks.is_empty() {
        v.push("No tolerance was asked for (`--tolerance QUANTITY=REL` checks one).".into());
    }
    let within = |r: f64| diffs.iter().filter(|d| d.max_rel <= r).count();
    v.push(format!(
        "Of {} quantities compared, {} agree within 1% of their scale (their largest absolute value, shared by a velocity's components and by the probes' pressures) and {} within 10%.",
        diffs.len(),
        within(0.01),
        within(0.1)
    ));
    // The largest differences among the curves and the analytical figures; metrics (often
    // near zero in both runs, where a relative difference says little) are counted apart.
    let mut worst: Vec<&Diff> = diffs
        .iter()
        .filter(|d| d.max_abs > 0.0 && !d.quantity.starts_with("metric."))
        .collect();
    worst.sort_by(|a, b| b.max_rel.total_cmp(&a.max_rel));
    let metrics: Vec<&Diff> = diffs
        .iter()
        .filter(|d| d.quantity.starts_with("metric."))
        .collect();
    if !metrics.is_empty() {
        v.push(format!(
            "Metrics of summary.json: {} of {} within 1% (the full table lists them all).",
            metrics.iter().filter(|d| d.max_rel <= 0.01).count(),
            metrics.len()
        ));
    }
    for (k, d) in worst.iter().take(3).enumerate() {
        let (what, unit) = words(&d.quantity);
        v.push(format!(
            "{} difference: {what}, by {} ({:.1}% of its largest value {}){}: {la} {}, {lb} {}.",
            ["Largest", "Second largest", "Third largest"][k],
            with_unit(d.max_abs, unit),
            100.0 * d.max_rel,
            with_unit(d.scale, unit),
            at(d),
            fmt(d.a_at),
            fmt(d.b_at)
        ));
    }
    v
}

/// The kinds of quantity, in the order the tables give them.
const GROUPS: &[(&str, &str)] = &[
    ("analytic.", "Against the analytical solution"),
    ("trace.", "Particle traces"),
    ("probe.", "Fluid probes"),
    ("metric.", "Metrics of summary.json"),
];

/// The tolerance table (when any was asked for) and one table per kind of quantity.
pub fn tables(
    checks: &[ToleranceResult],
    diffs: &[Diff],
    la: &str,
    lb: &str,
) -> Vec<(String, Vec<String>, Vec<Vec<String>>)> {
    let mut t = Vec::new();
    if !checks.is_empty() {
        let passed = checks.iter().all(|c| c.passed);
        t.push((
            format!("Tolerances: {}", if passed { "passed" } else { "FAILED" }),
            [
                "quantity",
                "allowed max rel",
                "worst quantity",
                "max rel",
                "result",
            ]
            .map(String::from)
            .to_vec(),
            checks
                .iter()
                .map(|c| {
                    vec![
                        c.quantity.clone(),
                        fmt(c.max_rel_allowed),
                        c.worst_quantity.clone(),
                        fmt(c.worst_max_rel),
                        if c.passed { "ok".into() } else { "FAIL".into() },
                    ]
                })
                .collect(),
        ));
    }
    let head: Vec<String> = [
        "quantity", "unit", "samples", "max abs", "rms abs", "max rel", "rms rel", "at",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([format!("{la} at"), format!("{lb} at")])
    .collect();
    for (prefix, heading) in GROUPS {
        let rows: Vec<Vec<String>> = diffs
            .iter()
            .filter(|d| d.quantity.starts_with(prefix))
            .map(row)
            .collect();
        if !rows.is_empty() {
            t.push((format!("Full table: {heading}"), head.clone(), rows));
        }
    }
    t
}

fn row(d: &Diff) -> Vec<String> {
    let (_, unit) = words(&d.quantity);
    vec![
        d.quantity.clone(),
        unit.to_string(),
        d.samples.to_string(),
        fmt(d.max_abs),
        fmt(d.rms_abs),
        fmt(d.max_rel),
        fmt(d.rms_rel),
        d.at.filter(|_| d.max_abs > 0.0).map_or("-".into(), |x| {
            let unit = match d.axis.as_str() {
                "Tv" => "(Tv)",
                "z/H" => "(z/H)",
                _ => "s",
            };
            format!("{} {unit}", fmt(x))
        }),
        fmt(d.a_at),
        fmt(d.b_at),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantities_read_as_words_with_units() {
        assert_eq!(words("trace.7.vz"), ("particle 7's vz".into(), "m/s"));
        assert_eq!(
            words("probe.interface.p"),
            ("the fluid's p at probe interface".into(), "Pa")
        );
    }

    #[test]
    fn the_verdict_names_the_runs_and_the_largest_difference() {
        let d =
            super::super::diff("trace.1.vz", "time", &[(0.1, 1.0, 0.9), (0.2, 2.0, 2.0)]).unwrap();
        let v = verdict(&[], &[d], "a (native)", "b (external)");
        // |1.0 - 0.9| = 0.1 over the scale 2.0: 5.0%.
        let line = v.iter().find(|l| l.starts_with("Largest")).unwrap();
        assert!(
            line.contains("particle 1's vz, by 0.1000 m/s (5.0%"),
            "{line}"
        );
        assert!(
            line.contains("a (native) 1.000, b (external) 0.9000"),
            "{line}"
        );
    }
}
