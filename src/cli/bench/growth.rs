//! `bridge bench growth`: the collapse ([`super::cases::collapse`]) at sizes from 1,000 to
//! 200,000 spheres, the same timed steps at every size (the box grows sideways, so each
//! sphere goes through the same crash whatever the size). Prints the cost per
//! particle-step of every run, the memory the native state holds per particle, and how far
//! the native cost per particle-step spreads over the sizes (the goal: within 1.5x).

use super::cases;
use super::native::Timing;
use super::report;
use super::BenchError;
use super::DemOptions;

pub const SIZES: [usize; 6] = [1_000, 3_000, 10_000, 30_000, 100_000, 200_000];
/// 4 ms of the crash: the spheres hit the floor and every layer comes to rest on the one
/// below (the top layer after about 3.8 ms).
pub const STEPS: u64 = 2_000;

fn ns(t: &Timing) -> f64 {
    1e9 / t.rate()
}

pub fn run(sizes: &[usize], steps: u64, opts: &DemOptions) -> Result<(), BenchError> {
    println!(
        "growth: the collapse (10 layers, 0.5 m/s into the floor) at {} sizes, {steps} steps each",
        sizes.len()
    );
    let mut rows = Vec::new();
    for &n in sizes {
        let scene = cases::collapse(n)?;
        let (model, initial, case) = super::scene_case(&scene, &format!("collapse-{n}"))?;
        println!("collapse-{n}:");
        let runs = super::run_case(&model, &initial, Some(&case), 0, steps, opts)?;
        rows.push((n, runs));
    }
    println!("growth: ns per particle-step (native memory per particle in bytes)");
    let mut head = format!("  {:>8}", "spheres");
    if let Some((_, r)) = rows.first() {
        for (t, _) in &r.native {
            head.push_str(&format!(" {:>18}", report::native_name(*t)));
        }
        for (p, _) in &r.liggghts {
            head.push_str(&format!(" {:>22}", report::liggghts_name(*p)));
        }
    }
    println!("{head} {:>10}", "B/particle");
    for (n, r) in &rows {
        let mut line = format!("  {n:>8}");
        for (_, t) in &r.native {
            line.push_str(&format!(" {:>18.1}", ns(t)));
        }
        for (_, t) in &r.liggghts {
            line.push_str(&format!(" {:>22.1}", ns(t)));
        }
        let bytes = r.native.first().and_then(|x| x.1.bytes_per_particle);
        println!("{line} {:>10.0}", bytes.unwrap_or(f64::NAN));
    }
    for (k, &t) in opts.threads.iter().enumerate() {
        let costs: Vec<f64> = rows
            .iter()
            .filter_map(|(_, r)| r.native.get(k).map(|x| ns(&x.1)))
            .collect();
        let (lo, hi) = costs
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &c| (a.min(c), b.max(c)));
        println!(
            "  {}: cost per particle-step from {lo:.1} to {hi:.1} ns, spread {:.2}x",
            report::native_name(t),
            hi / lo
        );
    }
    Ok(())
}
