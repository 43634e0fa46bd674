//! The paper's four findings on its sandpiles (section 4.2 and the conclusions), each checked
//! on the study's seed averages:
//! 1. water flattens the dip: relative dip wet < dry (four pairs);
//! 2. rolling resistance raises the dip of monosized packings and lowers it for polydisperse
//!    ones: relative dip μr = 0.1 − μr = 0 > 0 (monosized), < 0 (polydisperse);
//! 3. polydispersity lowers the dip: polydisperse − monosized < 0;
//! 4. the monosized local void ratio follows a Gamma distribution: the Kolmogorov-Smirnov
//!    test of the fitted Gamma does not reject it (p ≥ 0.05).
//!
//! A difference Δ with error σ = √(σ_a² + σ_b²) agrees when it has the paper's sign and
//! |Δ| > 2σ, contradicts when it has the other sign and |Δ| > 2σ, and is not resolved
//! otherwise (|Δ| ≤ 2σ: within the errors is not a contradiction).

use serde::Serialize;

use super::stats::CaseSummary;
use crate::analysis::sandpile::table::paper_column;
use crate::scene::builtin::Column;

/// How many combined standard errors a difference must exceed to count.
pub const RESOLVE_SIGMAS: f64 = 2.0;

#[derive(Clone, Copy, Debug, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    Agrees,
    Contradicts,
    NotResolved,
    /// A case it needs was not run or not analysed.
    Missing,
}

impl Verdict {
    pub fn text(&self) -> &'static str {
        match self {
            Verdict::Agrees => "agrees",
            Verdict::Contradicts => "contradicts",
            Verdict::NotResolved => "not resolved",
            Verdict::Missing => "not run",
        }
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct Comparison {
    pub label: String,
    /// Ours: the difference (or the statistic) and its error.
    pub value: f64,
    pub err: f64,
    /// The paper's value of the same difference.
    pub paper: f64,
    pub verdict: Verdict,
}

#[derive(Clone, Debug, Serialize)]
pub struct Finding {
    pub title: String,
    pub comparisons: Vec<Comparison>,
    /// All agree: agrees; some agree, none contradicts: agrees in part; any contradiction:
    /// contradicts (or mixed beside agreements); none resolved: not resolved.
    pub verdict: String,
}

/// Δ = b − a of the relative dip (per cent), expected to have the sign `sign`.
fn dip_difference(
    cases: &[CaseSummary],
    a: Column,
    b: Column,
    sign: f64,
    label: String,
) -> Comparison {
    let get = |c: Column| cases.iter().find(|s| s.column == c && s.analysed > 0);
    let paper = |c: Column| {
        paper_column(c.polydisperse, c.rolling_friction(), c.wet)
            .map_or(f64::NAN, |p| p.relative_pressure_dip)
    };
    let paper_delta = paper(b) - paper(a);
    let (Some(sa), Some(sb)) = (get(a), get(b)) else {
        return Comparison {
            label,
            value: f64::NAN,
            err: f64::NAN,
            paper: paper_delta,
            verdict: Verdict::Missing,
        };
    };
    let (ea, eb) = (sa.relative_pressure_dip, sb.relative_pressure_dip);
    let d = 100.0 * (eb.mean - ea.mean);
    let s = 100.0 * (ea.err.powi(2) + eb.err.powi(2)).sqrt();
    Comparison {
        label,
        value: d,
        err: s,
        paper: paper_delta,
        verdict: sign_verdict(d, s, sign),
    }
}

pub fn sign_verdict(d: f64, s: f64, sign: f64) -> Verdict {
    if !d.is_finite() {
        return Verdict::Missing;
    }
    let resolved = d.abs() > RESOLVE_SIGMAS * s;
    if !resolved {
        // Also when s is NaN (no error known): nothing is resolved without an error.
        Verdict::NotResolved
    } else if d * sign > 0.0 {
        Verdict::Agrees
    } else {
        Verdict::Contradicts
    }
}

fn overall(c: &[Comparison]) -> String {
    let count = |v: Verdict| c.iter().filter(|x| x.verdict == v).count();
    let (agree, contra, open) = (
        count(Verdict::Agrees),
        count(Verdict::Contradicts),
        count(Verdict::NotResolved),
    );
    let n = c.len();
    let run = agree + contra + open;
    let head = match (agree, contra) {
        _ if run == 0 => "not run".to_string(),
        (a, 0) if a == run => "agrees".into(),
        (0, 0) => "not resolved".into(),
        (_, 0) => "agrees in part".into(),
        (0, _) => "contradicts".into(),
        _ => "mixed".into(),
    };
    format!("{head} ({agree} agree, {contra} contradict, {open} not resolved, of {n})")
}

fn name(c: Column) -> String {
    format!(
        "{} μr = {}",
        if c.polydisperse { "poly" } else { "mono" },
        c.rolling_friction()
    )
}

/// The paper's four findings against the study's seed means.
pub fn check(cases: &[CaseSummary]) -> Vec<Finding> {
    vec![
        water(cases),
        rolling(cases),
        polydispersity(cases),
        gamma(cases),
    ]
}

/// 1. Water flattens the dip.
fn water(cases: &[CaseSummary]) -> Finding {
    let col = Column::of;
    let mut c = Vec::new();
    for (p, r) in [(false, false), (false, true), (true, false), (true, true)] {
        let (dry, wet) = (col(p, r, false), col(p, r, true));
        c.push(dip_difference(
            cases,
            dry,
            wet,
            -1.0,
            format!("{}: wet − dry (%)", name(dry)),
        ));
    }
    finding("Water flattens the dip (relative dip wet < dry)", c)
}

/// 2. Rolling resistance raises the monosized dip and lowers the polydisperse one.
fn rolling(cases: &[CaseSummary]) -> Finding {
    let col = Column::of;
    let mut c = Vec::new();
    for (p, w) in [(false, false), (false, true), (true, false), (true, true)] {
        let (a, b) = (col(p, false, w), col(p, true, w));
        let sign = if p { -1.0 } else { 1.0 };
        c.push(dip_difference(
            cases,
            a,
            b,
            sign,
            format!(
                "{} {}: μr 0.1 − 0 (%), paper {}",
                if p { "poly" } else { "mono" },
                if w { "wet" } else { "dry" },
                if p { "< 0" } else { "> 0" }
            ),
        ));
    }
    finding(
        "Rolling resistance raises the dip for monosized and lowers it for polydisperse packings",
        c,
    )
}

/// 3. Polydispersity lowers the dip.
fn polydispersity(cases: &[CaseSummary]) -> Finding {
    let col = Column::of;
    let mut c = Vec::new();
    for (r, w) in [(false, false), (true, false), (false, true), (true, true)] {
        let (a, b) = (col(false, r, w), col(true, r, w));
        c.push(dip_difference(
            cases,
            a,
            b,
            -1.0,
            format!(
                "μr = {} {}: poly − mono (%)",
                a.rolling_friction(),
                if w { "wet" } else { "dry" }
            ),
        ));
    }
    finding("Polydispersity lowers the dip", c)
}

/// 4. The monosized void ratio follows a Gamma distribution.
fn gamma(cases: &[CaseSummary]) -> Finding {
    let col = Column::of;
    let mut c = Vec::new();
    for (r, w) in [(false, false), (false, true), (true, false), (true, true)] {
        let m = col(false, r, w);
        let s = cases.iter().find(|s| s.column == m && s.analysed > 0);
        let p = s.map_or(f64::NAN, |s| s.gamma_ks_p_median);
        c.push(Comparison {
            label: format!(
                "mono μr = {} {}: KS p-value of the Gamma fit (median over seeds), D = {}",
                m.rolling_friction(),
                if w { "wet" } else { "dry" },
                s.map_or("-".into(), |s| format!("{:.3}", s.gamma_ks_d.mean))
            ),
            value: p,
            err: f64::NAN,
            paper: f64::NAN,
            verdict: match s {
                None => Verdict::Missing,
                Some(_) if !p.is_finite() => Verdict::Missing,
                Some(_) if p >= 0.05 => Verdict::Agrees,
                Some(_) => Verdict::Contradicts,
            },
        });
    }
    finding(
        "The monosized local void ratio follows a Gamma distribution (KS p ≥ 0.05: not rejected)",
        c,
    )
}

fn finding(title: &str, comparisons: Vec<Comparison>) -> Finding {
    Finding {
        title: title.into(),
        verdict: overall(&comparisons),
        comparisons,
    }
}
