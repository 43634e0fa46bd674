//! The whole sandpile projected from measured segments: the pour schedule gives the
//! particles present at every DEM step, the segments give what a step costs at a given
//! number of particles, and the sum over the steps of the run is the projection.
//!
//! Assumptions (printed with the figures):
//! - N(t) is the scene's own pour ([`schedule`], the solver's `PourState` run without a
//!   pile): every particle owed is placed, and none leaves the domain (no removal; the
//!   segments report the particles actually removed so far). After the last insertion N
//!   stays at the pour's count until the end of the run.
//! - The DEM's cost per particle-step is a function of N through the measured stages
//!   (piecewise linear between them, the smallest stage's below): [`Growth::Flat`] holds
//!   the cost of the largest stage from there on; [`Growth::Linear`] goes on growing
//!   linearly in N with the slope between the last two stages (never below the flat
//!   figure).
//! - The exchange's and the fluid's seconds per exchange are a + b N (work per cell and per
//!   particle): linear through the stages and beyond with the last two stages' slope
//!   (never below the last stage's figure); with one stage, held at its figure.
//! - The run ends at the stop's `min_time` (the earliest it can end) or at `time.end` (the
//!   latest); both are projected.

use native_solver::dem::insertion::{PourSpec, PourState};

/// Insertion events of a pour for steps of `dt` from t = 0: (step, particles present from
/// that step on), in order, up to `last_step`.
pub fn schedule(spec: &PourSpec, dt: f64, last_step: u64) -> Vec<(u64, usize)> {
    let mut pour = PourState::new(spec, 1);
    let mut events = Vec::new();
    while let Some(step) = pour.next_event_step(spec, dt) {
        if step > last_step {
            break;
        }
        // An empty domain: the schedule only, not the pile (see the module doc).
        if !pour.place(spec, step as f64 * dt, &[], &[]).is_empty() {
            events.push((step, pour.inserted));
        }
    }
    events
}

/// The particles present during each step `first..=last` (the count after the step, as
/// the segments count it) as runs of equal N: (steps, N).
pub fn runs(events: &[(u64, usize)], first: u64, last: u64) -> Vec<(u64, usize)> {
    let mut out = Vec::new();
    for (k, &(step, n)) in events.iter().enumerate() {
        let until = events
            .get(k + 1)
            .map_or(u64::MAX, |e| e.0.saturating_sub(1));
        let (a, b) = (step.max(first), until.min(last));
        if a <= b {
            out.push((b - a + 1, n));
        }
    }
    out
}

/// Sum over the steps `first..=last` of the particles present.
pub fn particle_steps(events: &[(u64, usize)], first: u64, last: u64) -> f64 {
    runs(events, first, last)
        .iter()
        .map(|&(s, n)| s as f64 * n as f64)
        .sum()
}

/// What one measured segment cost, per unit.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Costs {
    /// Mean particles present during the segment.
    pub particles: f64,
    /// DEM seconds per particle-step.
    pub dem: f64,
    /// Exchange seconds per exchange.
    pub exchange: f64,
    /// Fluid seconds per exchange.
    pub fluid: f64,
}

/// How the costs go on beyond the largest measured stage (module doc).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum Growth {
    Flat,
    Linear,
}

/// One cost of [`Costs`] at `n` particles, from stages sorted by particles.
fn cost_at(stages: &[Costs], n: f64, growth: Growth, of: impl Fn(&Costs) -> f64) -> f64 {
    let Some(last) = stages.last() else {
        return 0.0;
    };
    let first = &stages[0];
    if stages.len() == 1 || last.particles <= first.particles {
        return of(last);
    }
    // Piecewise linear between the stages.
    for w in stages.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        if n <= b.particles {
            let f = ((n - a.particles) / (b.particles - a.particles)).max(0.0);
            return of(a) + f * (of(b) - of(a));
        }
    }
    match growth {
        Growth::Flat => of(last),
        Growth::Linear => {
            let prev = &stages[stages.len() - 2];
            let slope = (of(last) - of(prev)) / (last.particles - prev.particles);
            of(last) + slope.max(0.0) * (n - last.particles)
        }
    }
}

/// The projected seconds of a whole run, by part.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Projection {
    pub steps: u64,
    pub particle_steps: f64,
    pub exchanges: f64,
    pub dem: f64,
    pub exchange: f64,
    pub fluid: f64,
}

impl Projection {
    pub fn total(&self) -> f64 {
        self.dem + self.exchange + self.fluid
    }
}

/// The run of steps `1..=steps` at the `stages`' costs; `interval`: DEM steps per exchange
/// (None: a dry run).
pub fn project(
    events: &[(u64, usize)],
    steps: u64,
    interval: Option<u64>,
    stages: &[Costs],
    growth: Growth,
) -> Projection {
    let mut sorted = stages.to_vec();
    sorted.sort_by(|a, b| a.particles.total_cmp(&b.particles));
    let mut p = Projection {
        steps,
        ..Projection::default()
    };
    for (s, n) in runs(events, 1, steps) {
        let (s, nf) = (s as f64, n as f64);
        p.particle_steps += s * nf;
        p.dem += s * nf * cost_at(&sorted, nf, growth, |c| c.dem);
        if let Some(i) = interval {
            let x = s / i.max(1) as f64;
            p.exchanges += x;
            p.exchange += x * cost_at(&sorted, nf, Growth::Linear, |c| c.exchange);
            p.fluid += x * cost_at(&sorted, nf, Growth::Linear, |c| c.fluid);
        }
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;
    use native_solver::dem::insertion::{Region, SizeDistribution};
    use native_solver::Vec3;

    /// 1000 particles/s every 0.01 s, at most 30, steps of 1 ms.
    fn small_pour() -> PourSpec {
        PourSpec {
            region: Region::Box {
                min: Vec3::zeros(),
                max: Vec3::repeat(1.0),
            },
            count: 30,
            rate: 1000.0,
            start: 0.0,
            interval: 0.01,
            sizes: SizeDistribution::Mono(0.001),
            material: 0,
            velocity: Vec3::zeros(),
            seed: 1,
            max_attempts: 100,
        }
    }

    #[test]
    fn the_schedule_and_its_sum_match_a_hand_count() {
        let ev = schedule(&small_pour(), 1e-3, 50);
        // Owed at t: floor(1000 t) + 1, at most 30: 1 at t = 0, 11 at 0.01 s, 21 at
        // 0.02 s, 30 at 0.03 s; nothing more is due after the count is reached.
        assert_eq!(ev, vec![(0, 1), (10, 11), (20, 21), (30, 30)]);
        // Steps 1..=50: 9 x 1 + 10 x 11 + 10 x 21 + 21 x 30, counted by hand. Exact
        // (integers in f64).
        assert_eq!(particle_steps(&ev, 1, 50), 959.0);
        // A segment inside one run of N and one across an event.
        assert_eq!(particle_steps(&ev, 12, 15), 4.0 * 11.0);
        assert_eq!(particle_steps(&ev, 18, 22), 2.0 * 11.0 + 3.0 * 21.0);
    }

    #[test]
    fn the_projection_sums_cost_times_particles_over_the_steps() {
        let ev = schedule(&small_pour(), 1e-3, 50);
        // Two stages, at 10 and 20 particles: 1 and 2 us per particle-step.
        let st = |n: f64, c: f64| Costs {
            particles: n,
            dem: c,
            exchange: 10.0 * c,
            fluid: 100.0 * c,
        };
        let stages = [st(20.0, 2e-6), st(10.0, 1e-6)];
        let flat = project(&ev, 50, Some(10), &stages, Growth::Flat);
        // N = 1 and 11: below/at the first stage's 10 -> 1 us (flat below the smallest);
        // N = 11 is interpolated: 1.1 us; N = 21, 30 beyond 20: 2 us flat.
        let dem = 9.0 * 1.0 * 1e-6 + 110.0 * 1.1e-6 + 210.0 * 2e-6 + 630.0 * 2e-6;
        assert!((flat.dem - dem).abs() < 1e-15, "{} vs {dem}", flat.dem);
        assert_eq!(flat.particle_steps, 959.0);
        assert!((flat.exchanges - 5.0).abs() < 1e-12);
        // Linear: slope 0.1 us per particle beyond 20: N = 21 -> 2.1 us, N = 30 -> 3 us.
        let lin = project(&ev, 50, Some(10), &stages, Growth::Linear);
        let dem = 9.0 * 1e-6 + 110.0 * 1.1e-6 + 210.0 * 2.1e-6 + 630.0 * 3e-6;
        assert!((lin.dem - dem).abs() < 1e-15, "{} vs {dem}", lin.dem);
        // Fluid and exchange per exchange, linear in N whatever the growth: exchanges 0.9 at
        // 1 particle, 1 at 11, 1 at 21, 2.1 at 30 (100x and 10x the DEM cost).
        let fluid = 0.9 * 1e-4 + 1.1e-4 + 2.1e-4 + 2.1 * 3e-4;
        assert!(
            (lin.fluid - fluid).abs() < 1e-15,
            "{} vs {fluid}",
            lin.fluid
        );
        assert!((lin.exchange - 0.1 * fluid).abs() < 1e-15);
        assert_eq!((flat.fluid, flat.exchange), (lin.fluid, lin.exchange));
        // A dry run has no exchanges.
        let dry = project(&ev, 50, None, &stages, Growth::Flat);
        assert_eq!((dry.exchanges, dry.fluid, dry.exchange), (0.0, 0.0, 0.0));
    }
}
