//! `bridge bench`: speed of the native solver against the external engines, every ratio
//! measured on the same case in the same run.
//!
//! DEM (native on 1 and 2 threads against LIGGGHTS 3.8 serial and `mpirun -np 2`):
//! - `pile`: the dry pile of issue 10, pouring to rest ([`cases::pile`]);
//! - `collapse`: a 4000-sphere lattice crashing into a box ([`cases::collapse`]);
//! - `bed`: the settled 15,000-sphere bed ([`bed`]);
//! - `growth`: the collapse from 1,000 to 200,000 spheres, cost per particle-step and
//!   memory per particle ([`growth`]);
//! - `dem` (the default): all four.
//!
//! `BRIDGE_BENCH_SCENES=DIR` also writes each DEM case as a scene file `DIR/NAME.json`, to
//! run it with `bridge run` (comparing two versions' outputs).
//!
//! `fluid`: seconds per fluid step against bridgeInterFoam ([`fluid`]); `coupled`: see
//! `bench_fluid`.
//!
//! `sandpile`: the paper's full sandpile, segments timed at stages of the pour and the whole
//! run projected ([`sandpile`]).

mod bed;
mod cases;
mod error;
mod fluid;
mod growth;
mod liggghts;
mod native;
mod report;
mod sandpile;

use clap::{Args, Subcommand};

use native_solver::dem::particles::ParticleInit;
use native_solver::pipeline::DemModel;

pub use error::BenchError;
use report::CaseRuns;

#[derive(Args, Debug)]
pub struct BenchArgs {
    #[command(subcommand)]
    pub which: Option<Which>,
}

/// Options every DEM case takes.
#[derive(Args, Debug, Clone)]
pub struct DemOptions {
    /// Native thread counts (and LIGGGHTS process counts) to time.
    #[arg(long, value_delimiter = ',', default_value = "1,2")]
    pub threads: Vec<usize>,
    /// Time the native solver only.
    #[arg(long)]
    pub no_liggghts: bool,
    /// Rounds of the whole set of runs (native on each thread count, then LIGGGHTS on each
    /// process count), each round's ratios from runs minutes apart; with more than one,
    /// the median ratio over the rounds too (for a machine whose speed drifts).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    pub rounds: u32,
}

#[derive(Subcommand, Debug)]
pub enum Which {
    /// Seconds per fluid step, native against bridgeInterFoam on the same meshes.
    Fluid {
        /// Timed fluid steps on the settling mesh (a quarter of them on 40 x 20 x 100).
        #[arg(long, default_value_t = 200)]
        steps: usize,
        /// Timed fluid steps on the 100^3 box.
        #[arg(long, default_value_t = 5)]
        big_steps: usize,
        /// Time the native solver only.
        #[arg(long)]
        no_foam: bool,
    },
    /// Wall time of coupled scenes, native against external.
    Coupled {
        /// Scenes to run in both modes.
        #[arg(long, value_delimiter = ',', default_value = "settling,consolidation")]
        scenes: Vec<String>,
    },
    /// Pile, collapse, bed and growth curve (the default).
    Dem {
        #[command(flatten)]
        opts: DemOptions,
    },
    /// The dry pile: 3000 spheres poured onto a disc with a baffle, pouring to rest.
    Pile {
        /// Steps (the whole pile: 135,000).
        #[arg(long, default_value_t = cases::PILE_STEPS)]
        steps: u64,
        #[command(flatten)]
        opts: DemOptions,
    },
    /// A lattice of spheres crashing into a box and collapsing.
    Collapse {
        #[arg(long, default_value_t = cases::COLLAPSE_N)]
        particles: usize,
        #[arg(long, default_value_t = cases::COLLAPSE_STEPS)]
        steps: u64,
        #[command(flatten)]
        opts: DemOptions,
    },
    /// The settled 15,000-sphere bed.
    Bed {
        /// Number of spheres.
        #[arg(long, default_value_t = 15_000)]
        particles: usize,
        /// Timed steps (after 1,000 warm-up steps).
        #[arg(long, default_value_t = 4_000)]
        steps: u64,
        #[command(flatten)]
        opts: DemOptions,
    },
    /// The paper's full sandpile, dry and wet: segments timed at stages of the pour, the
    /// whole run projected in hours.
    Sandpile(sandpile::SandpileArgs),
    /// Cost per particle-step and memory per particle from 1,000 to 200,000 spheres.
    Growth {
        /// Sphere counts.
        #[arg(long, value_delimiter = ',', default_values_t = growth::SIZES)]
        sizes: Vec<usize>,
        /// Timed steps of the collapse at every size.
        #[arg(long, default_value_t = growth::STEPS)]
        steps: u64,
        #[command(flatten)]
        opts: DemOptions,
    },
}

/// Times one case natively on every thread count and in LIGGGHTS on as many processes, in
/// `opts.rounds` rounds; the runs of the first round are returned.
pub(crate) fn run_case(
    model: &DemModel,
    initial: &[ParticleInit],
    lg_case: Option<&liggghts::Case>,
    warmup: u64,
    steps: u64,
    opts: &DemOptions,
) -> Result<CaseRuns, BenchError> {
    let mut first = None;
    let mut ratios = Vec::new();
    for round in 1..=opts.rounds {
        if opts.rounds > 1 {
            println!("  round {round} of {}", opts.rounds);
        }
        let runs = run_round(model, initial, lg_case, (warmup, steps), opts)?;
        ratios.push(report::ratios(&runs));
        first.get_or_insert(runs);
    }
    if opts.rounds > 1 {
        report::median_ratios(&ratios);
    }
    Ok(first.unwrap_or_default())
}

/// One round of [`run_case`].
fn run_round(
    model: &DemModel,
    initial: &[ParticleInit],
    lg_case: Option<&liggghts::Case>,
    (warmup, steps): (u64, u64),
    opts: &DemOptions,
) -> Result<CaseRuns, BenchError> {
    let mut runs = CaseRuns::default();
    for &t in &opts.threads {
        let timing = native::time(model, initial, warmup, steps, t)?;
        report::line(&report::native_name(t), &timing);
        runs.native.push((t, timing));
    }
    let exe = crate::run::external::liggghts::find_liggghts();
    match (lg_case, exe) {
        (Some(case), Some(exe)) if !opts.no_liggghts => {
            for &p in &opts.threads {
                let timing = liggghts::time(&exe, case, p, warmup, steps)?;
                report::line(&report::liggghts_name(p), &timing);
                runs.liggghts.push((p, timing));
            }
        }
        (Some(_), None) if !opts.no_liggghts => println!(
            "  LIGGGHTS: not installed, native timed only ({})",
            crate::run::external::liggghts::INSTALL_HINT
        ),
        _ => {}
    }
    Ok(runs)
}

/// A scene case for both codes.
fn scene_case(
    scene: &crate::scene::format::Scene,
    name: &str,
) -> Result<(DemModel, Vec<ParticleInit>, liggghts::Case), BenchError> {
    if let Some(dir) = std::env::var_os("BRIDGE_BENCH_SCENES") {
        // The case as a scene file, to run it with `bridge run` (results compared between
        // versions).
        let path = std::path::Path::new(&dir).join(format!("{name}.json"));
        let text = serde_json::to_string_pretty(scene)?;
        std::fs::write(&path, text).map_err(BenchError::file(&path))?;
    }
    let (model, initial, _) = crate::scene::solver::build_model(scene);
    // LIGGGHTS' own pour: the bench measures LIGGGHTS' insertion.
    let pour_by = crate::run::external::pour::PourBy::Liggghts;
    let inp = crate::run::external::input::build_with(scene, pour_by)?;
    let mut files = vec![("particles.data".to_string(), inp.data)];
    files.extend(inp.meshes);
    let case = liggghts::Case {
        name: name.into(),
        script: inp.script,
        files,
    };
    Ok((model, initial, case))
}

fn pile(steps: u64, opts: &DemOptions) -> Result<(), BenchError> {
    let scene = cases::pile()?;
    let (model, initial, case) = scene_case(&scene, "pile")?;
    println!("pile: 3000 spheres of 2 mm poured at 1500/s onto a 25 mm disc with a 2 mm baffle, E = 5 MPa, dt = 2e-5 s, {steps} steps");
    run_case(&model, &initial, Some(&case), 0, steps, opts).map(|_| ())
}

fn collapse(n: usize, steps: u64, opts: &DemOptions) -> Result<(), BenchError> {
    let scene = cases::collapse(n)?;
    let (model, initial, case) = scene_case(&scene, &format!("collapse-{n}"))?;
    println!("collapse: {n} spheres of 2 mm, 10-layer lattice falling at 0.5 m/s into a box, E = 5 MPa, dt = 2e-6 s, {steps} steps");
    run_case(&model, &initial, Some(&case), 0, steps, opts).map(|_| ())
}

fn bed(n: usize, steps: u64, opts: &DemOptions) -> Result<(), BenchError> {
    let (model, initial, case, what) = bed::case(n)?;
    println!("{what}; {} warm-up + {steps} timed steps", bed::WARMUP);
    run_case(&model, &initial, Some(&case), bed::WARMUP, steps, opts).map(|_| ())
}

pub fn main(a: BenchArgs) -> i32 {
    let default = DemOptions {
        threads: vec![1, 2],
        no_liggghts: false,
        rounds: 1,
    };
    let result = match a.which.unwrap_or(Which::Dem { opts: default }) {
        Which::Fluid {
            steps,
            big_steps,
            no_foam,
        } => fluid::run(steps.max(1), big_steps.max(1), no_foam),
        Which::Coupled { scenes } => return super::bench_fluid::coupled(&scenes),
        Which::Sandpile(a) => return sandpile::main(a),
        Which::Pile { steps, opts } => pile(steps, &opts),
        Which::Collapse {
            particles,
            steps,
            opts,
        } => collapse(particles, steps, &opts),
        Which::Bed {
            particles,
            steps,
            opts,
        } => bed(particles, steps, &opts),
        Which::Growth { sizes, steps, opts } => growth::run(&sizes, steps, &opts),
        Which::Dem { opts } => pile(cases::PILE_STEPS, &opts)
            .and_then(|_| collapse(cases::COLLAPSE_N, cases::COLLAPSE_STEPS, &opts))
            .and_then(|_| bed(15_000, 4_000, &opts))
            .and_then(|_| growth::run(&growth::SIZES, growth::STEPS, &opts)),
    };
    match result {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("error: {e}");
            1
        }
    }
}
