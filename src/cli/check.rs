//! `bridge check SCENE`: validate and print what governs stability.

use clap::Args;

use crate::scene::{self, stability};

#[derive(Args, Debug)]
pub struct CheckArgs {
    /// A scene file or built-in name.
    pub scene: String,
    /// Override a scene field by its dotted path (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub sets: Vec<String>,
}

pub fn main(a: CheckArgs) -> i32 {
    // Parse first so that a bad dt still gets its full stability table.
    let parsed = scene::load_source(&a.scene).and_then(|(mut v, origin)| {
        for s in &a.sets {
            scene::overrides::apply(&mut v, s)?;
        }
        Ok((scene::from_value(v)?, origin))
    });
    let (sc, origin) = match parsed {
        Ok(x) => x,
        Err(e) => {
            eprint!("error: {e}");
            return 1;
        }
    };
    // Problems other than the time step come first: the stability table needs sound input.
    let validation = scene::validate::validate(&sc);
    if let Err(e) = &validation {
        if e.0.iter().any(|x| x.field != "time.dt") {
            eprint!("error: {e}");
            return 1;
        }
    }
    let report = stability::analyse(&sc);
    println!("scene: {} ({origin})", sc.name);
    println!(
        "particles: {} initial{}; walls: {}; contact: {:?}",
        sc.particles.len(),
        sc.pour
            .as_ref()
            .map(|p| format!(", {} poured at {} /s", p.count, p.rate))
            .unwrap_or_default(),
        sc.walls.len(),
        sc.contact.model
    );
    println!("time step dt = {:.3e} s", report.dt);
    println!("fastest expected impact: {:.3} m/s", report.v_max);
    for l in &report.limits {
        println!(
            "  {:<70} {:.3e} s  dt/t = {:.3}  (safe dt <= {:.3e} s)",
            l.name,
            l.time,
            report.dt / l.time,
            l.dt_max
        );
    }
    for (what, ov, ratio) in &report.overlaps {
        println!(
            "  expected overlap, {:<55} {:.3e} m = {:.2}% of the radius",
            what,
            ov,
            100.0 * ratio
        );
    }
    println!("largest safe dt: {:.3e} s", report.dt_safe());
    for w in &report.warnings {
        println!("warning: {w}");
    }
    match validation {
        Ok(()) => {
            println!("OK");
            0
        }
        Err(e) => {
            eprint!("error: {e}");
            1
        }
    }
}
