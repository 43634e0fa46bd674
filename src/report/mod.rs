//! Reports on runs: [`compare`] (two runs, or a run against its analytical solution) and
//! [`sweep`] (a grid of settings, error against cost). Both write a self-contained
//! `report.html` (inline SVG plots made with plotters), `report.md` (with the plots beside it
//! as SVG files) and a JSON file of the numbers.

pub mod compare;
pub mod compare_sandpile;
pub mod error;
pub mod html;
pub mod jobs;
pub mod plot;
pub mod study;
pub mod sweep;
pub mod sweep_sandpile;

pub use error::{ArgError, ReportError};

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde_json::Value;

/// A CSV file read as text cells.
pub struct Table {
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// Reads a CSV file with a header line (quoted fields as RFC 4180; blank lines skipped;
    /// rows may be shorter or longer than the header).
    pub fn read(path: &Path) -> Result<Table, ReportError> {
        let text = std::fs::read(path)
            .map_err(|e| ReportError::io(format!("cannot read {}", path.display()), e))?;
        // bridge ends every row with a newline: a file that does not end so is cut off (a
        // run still writing, or killed, or a disk that filled), its last row partial.
        if !text.is_empty() && !text.ends_with(b"\n") {
            let line = text.iter().filter(|&&b| b == b'\n').count() + 1;
            return Err(ReportError::io(
                format!("{}", path.display()),
                std::io::Error::other(format!(
                    "cut off inside line {line} (no newline at the end): a run still writing, killed, or a full disk; give the folder of a run that ended"
                )),
            ));
        }
        let csv_err = |source| ReportError::Csv {
            path: path.to_path_buf(),
            source,
        };
        let mut r = csv::ReaderBuilder::new()
            .flexible(true)
            .from_reader(text.as_slice());
        let header = r
            .headers()
            .map_err(csv_err)?
            .iter()
            .map(String::from)
            .collect();
        let mut rows = Vec::new();
        for rec in r.records() {
            rows.push(rec.map_err(csv_err)?.iter().map(String::from).collect());
        }
        Ok(Table { header, rows })
    }

    pub fn col(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    pub fn num(&self, row: usize, col: usize) -> f64 {
        self.rows[row]
            .get(col)
            .and_then(|s| s.parse().ok())
            .unwrap_or(f64::NAN)
    }
}

/// A run folder: its summary, scene and the CSV outputs that comparisons use.
pub struct RunDir {
    pub dir: PathBuf,
    pub summary: Value,
    pub scene: Value,
    /// (id -> columns -> samples (t, value))
    pub trace: BTreeMap<u64, BTreeMap<String, Vec<(f64, f64)>>>,
    /// (probe -> field -> samples)
    pub probes: BTreeMap<String, BTreeMap<String, Vec<(f64, f64)>>>,
}

pub const TRACE_FIELDS: [&str; 6] = ["x", "y", "z", "vx", "vy", "vz"];
pub const PROBE_FIELDS: [&str; 7] = ["ux", "uy", "uz", "p", "p_rgh", "alpha", "voidfraction"];

impl RunDir {
    pub fn open(dir: &Path) -> Result<RunDir, ReportError> {
        let json = |name: &str| -> Result<Value, ReportError> {
            let p = dir.join(name);
            let text =
                std::fs::read_to_string(&p).map_err(|source| ReportError::NotARunFolder {
                    dir: dir.to_path_buf(),
                    source,
                })?;
            serde_json::from_str(&text).map_err(|source| ReportError::Json { path: p, source })
        };
        let summary = json("summary.json")?;
        let scene = json("scene.json")?;
        // trace.csv and probes.csv may be absent; one that is there must read whole.
        let optional = |name: &str| -> Result<Option<Table>, ReportError> {
            let p = dir.join(name);
            if p.exists() {
                Table::read(&p).map(Some)
            } else {
                Ok(None)
            }
        };
        let mut trace: BTreeMap<u64, BTreeMap<String, Vec<(f64, f64)>>> = BTreeMap::new();
        if let Some(t) = optional("trace.csv")? {
            let (Some(ct), Some(ci)) = (t.col("time"), t.col("id")) else {
                return Err(ReportError::Missing(format!(
                    "{}: trace.csv has no time/id",
                    dir.display()
                )));
            };
            let cols: Vec<(usize, &str)> = TRACE_FIELDS
                .iter()
                .filter_map(|f| t.col(f).map(|c| (c, *f)))
                .collect();
            for r in 0..t.rows.len() {
                let id: u64 = t.rows[r][ci].parse().unwrap_or(u64::MAX);
                let time = t.num(r, ct);
                let e = trace.entry(id).or_default();
                for &(c, f) in &cols {
                    e.entry(f.to_string())
                        .or_default()
                        .push((time, t.num(r, c)));
                }
            }
        }
        let mut probes: BTreeMap<String, BTreeMap<String, Vec<(f64, f64)>>> = BTreeMap::new();
        if let Some(t) = optional("probes.csv")? {
            if let (Some(ct), Some(cp)) = (t.col("time"), t.col("probe")) {
                let cols: Vec<(usize, &str)> = PROBE_FIELDS
                    .iter()
                    .filter_map(|f| t.col(f).map(|c| (c, *f)))
                    .collect();
                for r in 0..t.rows.len() {
                    let e = probes.entry(t.rows[r][cp].clone()).or_default();
                    for &(c, f) in &cols {
                        e.entry(f.to_string())
                            .or_default()
                            .push((t.num(r, ct), t.num(r, c)));
                    }
                }
            }
        }
        Ok(RunDir {
            dir: dir.to_path_buf(),
            summary,
            scene,
            trace,
            probes,
        })
    }

    pub fn metric(&self, name: &str) -> Option<f64> {
        self.summary["metrics"][name].as_f64()
    }

    pub fn name(&self) -> String {
        self.summary["scene"].as_str().unwrap_or("?").to_string()
    }
}

/// Linear interpolation of samples sorted by x; None outside their range.
pub fn interpolate(s: &[(f64, f64)], x: f64) -> Option<f64> {
    let (first, last) = (s.first()?, s.last()?);
    let slack = 1e-9 * (last.0 - first.0).abs().max(1e-300);
    if x < first.0 - slack || x > last.0 + slack {
        return None;
    }
    let k = s.partition_point(|p| p.0 < x);
    if k < s.len() && s[k].0 == x {
        return Some(s[k].1);
    }
    if k == 0 {
        return Some(first.1);
    }
    if k == s.len() {
        return Some(last.1);
    }
    let (a, b) = (s[k - 1], s[k]);
    Some(a.1 + (b.1 - a.1) * (x - a.0) / (b.0 - a.0))
}

/// `*` matches any run of characters, `?` any one character (the whole name must match).
pub fn glob(pattern: &str, name: &str) -> bool {
    wildmatch::WildMatch::new(pattern).matches(name)
}

pub fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// A number for tables: 4 significant digits.
pub fn fmt(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if (1e-3..1e5).contains(&a) {
        let digits = (3 - a.log10().floor() as i32).max(0) as usize;
        format!("{x:.digits$}")
    } else {
        format!("{x:.3e}")
    }
}

pub use html::Report;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glob_matches_whole_names() {
        assert!(glob("trace.*.z", "trace.1.z"));
        assert!(glob("*", ""));
        assert!(glob("metric.*", "metric.terminal_velocity"));
        assert!(!glob("trace.*.z", "trace.1.vz.x"));
        assert!(!glob("trace.*.z", "probe.a.z"));
        assert!(glob("trace.?.z", "trace.1.z") && !glob("trace.?.z", "trace.12.z"));
    }

    #[test]
    fn a_pathological_glob_returns_at_once() {
        // `*a` twenty times then `b`, against 100 `a`s: a backtracking matcher tries about
        // C(100, 20) = 5e20 splits; a linear one a few thousand steps.
        let pattern = format!("{}b", "*a".repeat(20));
        let name = "a".repeat(100);
        let t0 = std::time::Instant::now();
        assert!(!glob(&pattern, &name));
        assert!(glob(&pattern, &format!("{name}b")));
        // Generous for a loaded machine; the backtracking matcher would take years.
        assert!(t0.elapsed().as_secs_f64() < 1.0, "{:?}", t0.elapsed());
    }

    #[test]
    fn tables_read_quoted_fields() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("t.csv");
        std::fs::write(&p, "a,b\n\"x, \"\"y\"\"\",2\n\n3\n").unwrap();
        let t = Table::read(&p).unwrap();
        assert_eq!(t.header, ["a", "b"]);
        assert_eq!(t.rows, vec![vec!["x, \"y\"", "2"], vec!["3"]]);
        let Err(e) = Table::read(&dir.path().join("missing.csv")) else {
            panic!("a missing file reads");
        };
        assert!(e.to_string().starts_with("cannot read "), "{e}");
    }
}
