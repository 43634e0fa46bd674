//! The sweep's files: sweep.csv, sweep.json and the report (the verdict: the Pareto-optimal
//! settings, the most accurate and the cheapest; the Pareto plot; the table of runs).

use serde_json::json;

use super::super::{fmt, plot, Report, ReportError};
use super::{Point, Reference, SweepOptions};

/// The scene as the report names it: a built-in by its name, a file by the scene's name and
/// the file's (not the folder it was in).
fn scene_title(o: &SweepOptions) -> String {
    match crate::scene::parse(&o.scene, &o.sets) {
        Ok((sc, _)) if sc.name != o.scene => {
            let file = std::path::Path::new(&o.scene)
                .file_name()
                .map_or(o.scene.clone(), |f| f.to_string_lossy().into_owned());
            format!("{} ({file})", sc.name)
        }
        _ => o.scene.clone(),
    }
}

fn error_definition(r: &Reference) -> &'static str {
    match r {
        Reference::Analytic => "settling: |terminal_velocity / terminal_velocity_reference - 1|; consolidation: terzaghi_rms (RMS of U - U_Terzaghi over 0 <= Tv <= 2)",
        Reference::Finest => "the largest rms_rel of the trace quantities against the most expensive run of the grid",
        Reference::Stiffest => super::super::sweep_sandpile::DEFINITION,
    }
}

/// The `analytic.*` quantities of the points, in first-seen order.
fn analytic_quantities(points: &[Point]) -> Vec<String> {
    let mut seen = std::collections::BTreeSet::new();
    points
        .iter()
        .flat_map(|p| p.analytic.iter().map(|a| a.0.clone()))
        .filter(|q| seen.insert(q.clone()))
        .collect()
}

/// sweep.csv: one row per grid point, quoted where a field holds a comma, a quote or a line
/// break (RFC 4180); numbers as `{}` writes them.
fn sweep_csv(paths: &[&str], points: &[Point]) -> std::io::Result<Vec<u8>> {
    let quantities = analytic_quantities(points);
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut head: Vec<String> = vec!["label".into(), "mode".into()];
    head.extend(paths.iter().map(|p| p.to_string()));
    head.extend(["status", "wall_seconds", "error", "pareto", "run"].map(String::from));
    for q in &quantities {
        head.extend(["max_abs", "rms_abs", "max_rel"].map(|m| format!("{q}.{m}")));
    }
    w.write_record(&head)?;
    for p in points {
        let mut row: Vec<String> = vec![p.label.clone(), p.mode.clone()];
        row.extend(p.settings.iter().map(|(_, v)| v.clone()));
        row.extend([
            p.status.clone(),
            p.wall_seconds.to_string(),
            p.error.to_string(),
            p.pareto.to_string(),
            p.dir.display().to_string(),
        ]);
        for q in &quantities {
            match p.analytic.iter().find(|a| &a.0 == q) {
                Some(a) => row.extend([a.1, a.2, a.3].map(|x| x.to_string())),
                None => row.extend([String::new(), String::new(), String::new()]),
            }
        }
        w.write_record(&row)?;
    }
    w.into_inner().map_err(|e| e.into_error())
}

/// The sweep in words: the Pareto-optimal settings, the most accurate and the cheapest run,
/// and the runs that failed.
fn verdict(points: &[Point]) -> Vec<String> {
    let ok: Vec<&Point> = points
        .iter()
        .filter(|p| p.error.is_finite() && p.wall_seconds.is_finite())
        .collect();
    let mut v = Vec::new();
    let desc = |p: &Point| {
        format!(
            "{} ({}): error {} in {} s",
            p.label,
            p.mode,
            fmt(p.error),
            fmt(p.wall_seconds)
        )
    };
    let front: Vec<String> = ok.iter().filter(|p| p.pareto).map(|p| desc(p)).collect();
    v.push(format!(
        "Pareto-optimal ({} of {} runs): {}.",
        front.len(),
        points.len(),
        front.join("; ")
    ));
    if let Some(best) = ok.iter().min_by(|a, b| a.error.total_cmp(&b.error)) {
        v.push(format!("Most accurate: {}.", desc(best)));
    }
    if let Some(fast) = ok
        .iter()
        .min_by(|a, b| a.wall_seconds.total_cmp(&b.wall_seconds))
    {
        v.push(format!("Cheapest: {}.", desc(fast)));
    }
    let failed: Vec<&str> = points
        .iter()
        .filter(|p| !(p.error.is_finite() && p.wall_seconds.is_finite()))
        .map(|p| p.label.as_str())
        .collect();
    if !failed.is_empty() {
        v.push(format!(
            "Without an error figure (failed or skipped): {}.",
            failed.join("; ")
        ));
    }
    v
}

pub(super) fn write(o: &SweepOptions, points: &[Point]) -> Result<(), ReportError> {
    let io = |e: std::io::Error| ReportError::io(format!("writing in {}", o.out.display()), e);
    std::fs::create_dir_all(&o.out).map_err(io)?;
    write_data(o, points).map_err(io)?;
    let quantities = analytic_quantities(points);
    let (head, rows) = runs_table(points, &quantities);
    let mut tables = vec![("Runs".into(), head, rows)];
    if o.reference == Reference::Stiffest {
        tables.push(super::super::sweep_sandpile::table(points));
    }
    Report {
        title: format!("bridge sweep: {}", scene_title(o)),
        verdict: verdict(points),
        intro: intro(o, points),
        tables,
        plots: pareto_plot(o, points)?,
    }
    .write(&o.out)
    .map_err(io)
}

/// sweep.csv and sweep.json.
fn write_data(o: &SweepOptions, points: &[Point]) -> std::io::Result<()> {
    let paths: Vec<&str> = o.vary.iter().flat_map(|v| v.paths()).collect();
    let csv = sweep_csv(&paths, points)?;
    crate::output::write_atomic(&o.out.join("sweep.csv"), &csv)?;
    let front: Vec<&str> = points
        .iter()
        .filter(|p| p.pareto)
        .map(|p| p.label.as_str())
        .collect();
    let j = json!({
        "scene": o.scene,
        "vary": o.vary,
        "set": o.sets,
        "mode": o.mode,
        "reference": o.reference,
        "error_definition": error_definition(&o.reference),
        "cost": "wall_seconds of each run (summary.json), run with --no-record and output.vtk=false",
        "jobs": o.jobs,
        "pareto": front,
        "runs": points,
    });
    crate::output::write_atomic(
        &o.out.join("sweep.json"),
        serde_json::to_string_pretty(&j).expect("json").as_bytes(),
    )
}

/// The Pareto plot of the runs that gave an error and a cost (none if no run did).
fn pareto_plot(
    o: &SweepOptions,
    points: &[Point],
) -> Result<Vec<(String, String, String)>, ReportError> {
    let ok: Vec<&Point> = points
        .iter()
        .filter(|p| p.error.is_finite() && p.wall_seconds.is_finite())
        .collect();
    if ok.is_empty() {
        return Ok(Vec::new());
    }
    // Log axes where the values are positive and span more than a decade.
    let decades = |f: &dyn Fn(&Point) -> f64| {
        let v: Vec<f64> = ok.iter().map(|p| f(p)).collect();
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = v.iter().copied().fold(0.0, f64::max);
        lo > 0.0 && hi / lo > 10.0
    };
    let log = (decades(&|p| p.wall_seconds), decades(&|p| p.error));
    let pts: Vec<(f64, f64, String)> = ok
        .iter()
        .map(|p| (p.wall_seconds, p.error, p.label.clone()))
        .collect();
    let front_idx: Vec<usize> = (0..ok.len()).filter(|&i| ok[i].pareto).collect();
    let title = format!("{}: error against cost", scene_title(o));
    Ok(vec![(
        "pareto".to_string(),
        "Error against wall time: the Pareto-optimal settings (no other setting is both faster and more accurate) are filled red, labelled and joined; the others are blue circles, listed in the table below"
            .to_string(),
        plot::pareto(&title, &pts, &front_idx, log)?,
    )])
}

/// The table of runs: the setting, its cost and error, and beside the error the analytic
/// quantities a reader looks at first.
fn runs_table(points: &[Point], quantities: &[String]) -> (Vec<String>, Vec<Vec<String>>) {
    let shown: Vec<&String> = quantities
        .iter()
        .filter(|q| {
            [
                "analytic.vz",
                "analytic.water_entry_time",
                "analytic.isochrone.Tv=0.8",
                "free_fluid_terminal_velocity",
            ]
            .contains(&q.as_str())
        })
        .collect();
    let mut head: Vec<String> = vec!["setting".into()];
    head.extend(["wall time (s)", "error", "Pareto-optimal"].map(String::from));
    for q in &shown {
        head.push(format!("{q} max abs"));
        head.push(format!("{q} max rel"));
    }
    head.push("status".into());
    let rows = points
        .iter()
        .map(|p| {
            let mut r = vec![
                p.label.clone(),
                fmt(p.wall_seconds),
                fmt(p.error),
                if p.pareto { "yes".into() } else { "".into() },
            ];
            for q in &shown {
                let a = p.analytic.iter().find(|a| &a.0 == *q);
                r.push(a.map_or("-".into(), |a| fmt(a.1)));
                r.push(a.map_or("-".into(), |a| fmt(a.3)));
            }
            r.push(match &p.error_message {
                Some(e) => format!("{}: {e}", p.status),
                None => p.status.clone(),
            });
            r
        })
        .collect();
    (head, rows)
}

/// What was varied, the error's definition, the free-fluid reference where present, and
/// the cost.
fn intro(o: &SweepOptions, points: &[Point]) -> Vec<String> {
    let varied = o
        .vary
        .iter()
        .map(|v| format!("{} over {}", v.path, v.values.join(", ")))
        .collect::<Vec<_>>()
        .join("; ");
    let mut l = vec![
        format!("Varied: {varied}."),
        format!("Error: {}.", error_definition(&o.reference)),
    ];
    if points.iter().any(|p| {
        p.analytic
            .iter()
            .any(|a| a.0 == "free_fluid_terminal_velocity")
    }) {
        l.push("sweep.csv also holds free_fluid_terminal_velocity: |v / v_free - 1| against the same drag law's terminal velocity in unbounded still water (void fraction 1), a reference that depends on neither the cells nor the void fraction method.".into());
    }
    l.push("Cost: the wall time of each run on this machine (no recording, no VTK).".into());
    l
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::Value;

    fn point(label: &str, value: &str, dir: &str) -> Point {
        Point {
            label: label.into(),
            mode: "native".into(),
            settings: vec![("fluid.cells".into(), value.into())],
            dir: dir.into(),
            status: "ran".into(),
            error_message: None,
            wall_seconds: 1.5,
            error: 0.25,
            pareto: true,
            metrics: Value::Null,
            analytic: vec![("analytic.z".into(), 1e-7, 2.0, 0.5)],
        }
    }

    #[test]
    fn sweep_csv_quotes_commas_quotes_and_line_breaks() {
        let points = [
            point("cells=[20,10,30]", "[20,10,30]", "out/runs/a"),
            point("say \"hi\"", "x\ny", "out,dir/b"),
        ];
        let text = String::from_utf8(sweep_csv(&["fluid.cells"], &points).unwrap()).unwrap();
        assert_eq!(
            text,
            "label,mode,fluid.cells,status,wall_seconds,error,pareto,run,\
             analytic.z.max_abs,analytic.z.rms_abs,analytic.z.max_rel\n\
             \"cells=[20,10,30]\",native,\"[20,10,30]\",ran,1.5,0.25,true,out/runs/a,0.0000001,2,0.5\n\
             \"say \"\"hi\"\"\",native,\"x\ny\",ran,1.5,0.25,true,\"out,dir/b\",0.0000001,2,0.5\n"
        );
        // And it reads back field for field.
        let mut r = csv::Reader::from_reader(text.as_bytes());
        let rows: Vec<csv::StringRecord> = r.records().map(|r| r.unwrap()).collect();
        assert_eq!(&rows[1][0], "say \"hi\"");
        assert_eq!(&rows[1][2], "x\ny");
        assert_eq!(&rows[1][7], "out,dir/b");
    }
}
