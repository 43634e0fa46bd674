//! What `bridge bench` prints: one line per run, then the ratios of the same case measured
//! in the same run.

use super::native::Timing;

/// The runs of one case: native on each thread count, LIGGGHTS on each process count.
#[derive(Default)]
pub struct CaseRuns {
    pub native: Vec<(usize, Timing)>,
    pub liggghts: Vec<(usize, Timing)>,
}

fn plural(n: usize) -> &'static str {
    if n == 1 {
        ""
    } else {
        "s"
    }
}

pub fn native_name(threads: usize) -> String {
    format!("native {threads} thread{}", plural(threads))
}

pub fn liggghts_name(procs: usize) -> String {
    if procs == 1 {
        "LIGGGHTS serial".into()
    } else {
        format!("LIGGGHTS mpirun -np {procs}")
    }
}

pub fn line(name: &str, t: &Timing) {
    let mut extra = String::new();
    if let Some(b) = t.builds {
        extra.push_str(&format!(", {b} list builds"));
    }
    if let Some(c) = t.cpu_seconds {
        extra.push_str(&format!(", {c:.2} s on a core (calling thread)"));
    }
    if let Some(b) = t.bytes_per_particle {
        extra.push_str(&format!(", {b:.0} B/particle"));
    }
    println!(
        "  {name:<24} {:>8.2} s  {:.3e} particle-steps/s  kinetic {:.2e} -> {:.2e} J, coordination {:.2} -> {:.2}, particles {} -> {}{extra}",
        t.seconds,
        t.rate(),
        t.before.kinetic,
        t.after.kinetic,
        t.before.coordination,
        t.after.coordination,
        t.before.particles,
        t.after.particles,
    );
    phases_line(t);
}

/// `t`'s phases on a line of their own: `name seconds`, the parts of a phase (named
/// `phase.part`) in brackets after it.
fn phases_line(t: &Timing) {
    if t.phases.is_empty() {
        return;
    }
    let mut out = String::new();
    let mut open = false;
    for (name, s) in &t.phases {
        match name.split_once('.') {
            Some((_, part)) => {
                out.push_str(if open { ", " } else { " (" });
                out.push_str(&format!("{part} {s:.2}"));
                open = true;
            }
            None => {
                if open {
                    out.push(')');
                    open = false;
                }
                if !out.is_empty() {
                    out.push_str(", ");
                }
                out.push_str(&format!("{name} {s:.2}"));
            }
        }
    }
    if open {
        out.push(')');
    }
    println!("  {:<24} phases (s): {out}", "");
}

/// Speed ratio of two runs of the same steps: time of `b` over time of `a`.
fn speedup(a: &Timing, b: &Timing) -> f64 {
    b.seconds / a.seconds
}

/// The ratios of one round: for native on n threads, its speed against LIGGGHTS on n
/// processes and against native on 1 thread, where those were timed.
pub struct Ratio {
    pub threads: usize,
    pub liggghts: Option<f64>,
    pub one_thread: Option<f64>,
}

/// Native on n threads against native on 1 and against LIGGGHTS on n processes.
pub fn ratios(runs: &CaseRuns) -> Vec<Ratio> {
    let one = runs.native.iter().find(|(t, _)| *t == 1).map(|x| &x.1);
    let mut out = Vec::new();
    for (t, n) in &runs.native {
        let r = Ratio {
            threads: *t,
            liggghts: runs
                .liggghts
                .iter()
                .find(|(p, _)| p == t)
                .map(|l| speedup(n, &l.1)),
            one_thread: one.filter(|_| *t > 1).map(|o| speedup(n, o)),
        };
        let mut parts = Vec::new();
        if let Some(x) = r.liggghts {
            parts.push(format!("{x:.2}x {}", liggghts_name(*t)));
        }
        if let Some(x) = r.one_thread {
            parts.push(format!("{x:.2}x native 1 thread"));
        }
        if !parts.is_empty() {
            println!("  ratio {}: {}", native_name(*t), parts.join(", "));
        }
        out.push(r);
    }
    out
}

/// The median of each ratio over the rounds, with the lowest and highest.
pub fn median_ratios(rounds: &[Vec<Ratio>]) {
    let Some(first) = rounds.first() else {
        return;
    };
    let spread = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let m = 0.5 * (v[(n - 1) / 2] + v[n / 2]);
        format!("{m:.2}x (from {:.2} to {:.2}x)", v[0], v[v.len() - 1])
    };
    for (k, r) in first.iter().enumerate() {
        let mut parts = Vec::new();
        let all = |f: fn(&Ratio) -> Option<f64>| -> Option<Vec<f64>> {
            rounds
                .iter()
                .map(|round| round.get(k).and_then(f))
                .collect()
        };
        if let Some(v) = all(|r| r.liggghts) {
            parts.push(format!("{} {}", spread(v), liggghts_name(r.threads)));
        }
        if let Some(v) = all(|r| r.one_thread) {
            parts.push(format!("{} native 1 thread", spread(v)));
        }
        if !parts.is_empty() {
            println!(
                "  median of {} rounds, {}: {}",
                rounds.len(),
                native_name(r.threads),
                parts.join(", ")
            );
        }
    }
}
