//! An external pour placed by bridge: at each insertion event of the native schedule
//! bridge places the new spheres with the native pour's own code
//! ([`PourState::place`], native-solver/src/dem/insertion.rs) against the particles
//! LIGGGHTS has at that step (the dump the chunk ended with), and has LIGGGHTS create them.
//!
//! So the pour draws from bridge's seeded stream, which a checkpoint keeps (its state goes
//! into the payload, [`super::restart::Saved`]): a run resumed mid-pour places what is left
//! where the straight run does, and LIGGGHTS on several MPI ranks gets the same particles as
//! on one (LIGGGHTS' own `insert/rate/region` keeps its stream out of the restart file, and
//! draws on each rank in that rank's part of the region).
//!
//! The commands, per new sphere: `create_atoms T single x y z units box`, then `set atom ID
//! diameter D density RHO vx .. vy .. vz ..` (diameter first: density sets the mass from
//! it). Positions are written with Rust's shortest round-trip form, which LIGGGHTS reads
//! back exactly. LIGGGHTS numbers a created atom one above the largest id present, so when
//! the particles with the largest ids have left the box, placeholder atoms take the ids in
//! between and are deleted (`compress no`) before the run goes on: the new spheres get the
//! ids the native pour gives them, and no id is used twice. A sphere placed outside the
//! box (a cylinder region may reach out of the domain) is not created: the native pour
//! removes it at once, so both count it inserted and removed. A `run 0` follows (LIGGGHTS
//! needs a set-up after create_atoms; it computes the forces of the new spheres, as the
//! native step does after inserting) and `bridge_inserted`, the count summary.json reads
//! ([`super::counts`]), is set to bridge's count. The events of step 0 go before
//! LIGGGHTS' first run ([`Placement::first`]: it refuses a run without atoms).
//!
//! One difference remains: a sphere inserted natively at step n > 0 gets that step's second
//! half kick (velocity `v + a dt / 2` at step n), one created in LIGGGHTS between steps
//! starts at `v`; a constant offset of g dt / 2 in free fall (tests/external_pour.rs).

use std::fmt::Write as _;

use native_solver::dem::insertion::{PourSpec, PourState};
use native_solver::Vec3;

use super::counts::INSERTED;
use super::dump::Atoms;
use super::input::ID_OFFSET;
use crate::scene::format::Scene;
use crate::scene::v3;

/// The pour of a scene in external mode, placed by bridge.
#[derive(Clone, Debug)]
pub struct Placement {
    spec: PourSpec,
    state: PourState,
    /// The LIGGGHTS atom type of the pour's material.
    atom_type: usize,
    density: f64,
    dt: f64,
    /// LIGGGHTS' box.
    lo: Vec3,
    hi: Vec3,
}

impl Placement {
    /// The scene's pour (None without one); `names`: the materials in LIGGGHTS type order.
    pub fn of(scene: &Scene, names: &[String]) -> Option<Self> {
        let (model, initial, _) = crate::scene::solver::build_model(scene);
        let spec = model.pour?;
        let p = scene.pour.as_ref()?;
        let atom_type = names.iter().position(|n| *n == p.material)? + 1;
        // The native solver's first id (pipeline::DemState::new).
        let first_id = initial.iter().map(|p| p.id + 1).max().unwrap_or(0);
        Some(Self {
            state: PourState::new(&spec, first_id),
            spec,
            atom_type,
            density: scene.materials[&p.material].density,
            dt: scene.time.dt,
            lo: v3(&scene.domain.min),
            hi: v3(&scene.domain.max),
        })
    }

    /// The pour's progress, for a checkpoint.
    pub fn state(&self) -> &PourState {
        &self.state
    }

    /// Continues from a checkpoint's progress.
    pub fn restore(&mut self, state: PourState) {
        self.state = state;
    }

    /// The step of the next insertion event (None once the pour is complete).
    pub fn next_event(&self) -> Option<u64> {
        self.state.next_event_step(&self.spec, self.dt)
    }

    /// The LIGGGHTS commands that create what the pour owes at `atoms`' step, placed
    /// against `atoms`, ending with `run 0`; None when nothing is due.
    pub fn commands(&mut self, atoms: &Atoms) -> Option<String> {
        if self.next_event() != Some(atoms.steps) {
            return None;
        }
        let new = self
            .state
            .place(&self.spec, atoms.time, &atoms.pos, &atoms.radius);
        let mut s = String::new();
        // LIGGGHTS gives a created atom the largest id present plus one.
        let mut largest = atoms.id.iter().map(|i| i + ID_OFFSET).max().unwrap_or(0);
        let mut gaps = Vec::new();
        let centre = 0.5 * (self.lo + self.hi);
        for p in &new {
            // Outside LIGGGHTS' box: not created (the native pour removes it at once), so
            // counted as inserted and removed in both.
            if !(0..3).all(|k| p.position[k] >= self.lo[k] && p.position[k] < self.hi[k]) {
                continue;
            }
            let id = p.id + ID_OFFSET;
            if id > largest + 1 {
                for _ in largest + 1..id {
                    self.create(&mut s, centre);
                }
                gaps.push(format!("{}:{}", largest + 1, id - 1));
            }
            self.create(&mut s, p.position);
            let v = p.velocity;
            let _ = writeln!(
                s,
                "set atom {id} diameter {:e} density {:e} vx {:e} vy {:e} vz {:e}",
                p.diameter, self.density, v.x, v.y, v.z
            );
            largest = id;
        }
        if !gaps.is_empty() {
            let _ = writeln!(s, "group bridge_gap id {}", gaps.join(" "));
            let _ = writeln!(s, "delete_atoms group bridge_gap compress no");
            let _ = writeln!(s, "group bridge_gap delete");
        }
        let _ = writeln!(s, "variable {INSERTED} equal {}", self.state.inserted);
        s.push_str("run 0");
        Some(s)
    }

    /// [`Self::commands`] of step 0, against the scene's initial particles (as the data
    /// file has them), to go before LIGGGHTS' first run.
    pub fn first(&mut self, scene: &Scene) -> Option<String> {
        let atoms = Atoms {
            id: scene.particles.iter().map(|p| p.id).collect(),
            pos: scene.particles.iter().map(|p| v3(&p.position)).collect(),
            radius: scene.particles.iter().map(|p| 0.5 * p.diameter).collect(),
            ..Default::default()
        };
        self.commands(&atoms)
    }

    fn create(&self, s: &mut String, x: Vec3) {
        let t = self.atom_type;
        let _ = writeln!(
            s,
            "create_atoms {t} single {:e} {:e} {:e} units box",
            x.x, x.y, x.z
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene(particles: serde_json::Value) -> Scene {
        serde_json::from_value(serde_json::json!({
            "name": "p",
            "gravity": [0, 0, -9.81],
            "domain": {"min": [-0.005, -0.005, 0], "max": [0.005, 0.005, 0.01]},
            "time": {"dt": 1e-5, "end": 0.01, "output_interval": 0.005},
            "materials": {"m": {"density": 2500, "youngs_modulus": 5e6, "poisson_ratio": 0.3,
                                "restitution": 0.5, "friction": 0.3}},
            "contact": {"model": "hertz"},
            "particles": particles,
            "pour": {"region": {"type": "box", "min": [-0.004, -0.004, 0.006],
                                "max": [0.004, 0.004, 0.009]},
                     "count": 5, "rate": 4000, "interval": 0.001, "diameter": 0.001,
                     "material": "m"}
        }))
        .unwrap()
    }

    /// The schedule: one particle at step 0, then rate * interval = 4 at step 100; the ids
    /// follow the initial particle's (7), the gap to the largest id present (the initial
    /// particle left the box) filled by placeholders deleted again.
    #[test]
    fn events_follow_the_native_schedule_and_ids_skip_nothing() {
        let s = scene(serde_json::json!([{"id": 7, "position": [0, 0, 0.001],
                                          "diameter": 0.001, "material": "m"}]));
        let mut p = Placement::of(&s, &["m".to_string()]).unwrap();
        assert_eq!(p.next_event(), Some(0));
        let mut atoms = Atoms::default();
        let first = p.commands(&atoms).unwrap();
        // Scene id 8 is LIGGGHTS id 9: ids 1..8 are placeholders (nothing present).
        assert_eq!(first.matches("create_atoms").count(), 9, "{first}");
        assert!(
            first.contains("set atom 9 diameter 1e-3 density 2.5e3"),
            "{first}"
        );
        assert!(first.contains("group bridge_gap id 1:8\n"), "{first}");
        assert!(
            first.ends_with("variable bridge_inserted equal 1\nrun 0"),
            "{first}"
        );
        assert_eq!(p.next_event(), Some(100));
        atoms.steps = 50;
        assert!(p.commands(&atoms).is_none(), "no event at step 50");
        atoms.steps = 100;
        atoms.time = 100.0 * 1e-5;
        atoms.id = vec![8];
        atoms.pos = vec![native_solver::Vec3::new(0.0, 0.0, 0.0075)];
        atoms.radius = vec![0.0005];
        let second = p.commands(&atoms).unwrap();
        assert_eq!(second.matches("create_atoms").count(), 4, "{second}");
        assert!(!second.contains("bridge_gap"), "{second}");
        assert!(second.contains("set atom 13 "), "{second}");
        assert_eq!(p.next_event(), None, "5 inserted: complete");
    }
}
