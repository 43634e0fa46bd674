//! The DEM pipeline: a model (what the scene asked for, fixed during a run) and a state
//! (everything that evolves), advanced by [`step`]. Only the models the scene names run:
//! no rolling resistance code when every rolling friction is zero, no wall loop without
//! walls, no insertion without a pour, and no fluid code in a dry scene.
//!
//! [`coupled`] wraps the DEM with the fluid and the exchange when the scene has a fluid.

pub mod coupled;

use std::collections::HashMap;
use std::time::Instant;

use crate::dem::contact::{ContactLaw, ContactModel};
use crate::dem::energy::{energy, Energy};
use crate::dem::forces::{evaluate, ForceBuffers, ForceContext};
use crate::dem::insertion::{PourSpec, PourState};
use crate::dem::integrator::{self, kick_drag, kick_drag_drift, kick_drift};
use crate::dem::material::{Material, PairTable};
use crate::dem::neighbours::NeighbourList;
use crate::dem::particles::{ParticleInit, Particles};
use crate::dem::phases::{Phase, Phases};
use crate::dem::rolling::{ConstantTorque, Epsd, NoRolling, RollingLaw, RollingModel};
use crate::dem::walls::Wall;
use crate::math::{Aabb, Vec3};

/// A constant external force on one particle from a given time on (N).
#[derive(Clone, Debug, PartialEq)]
pub struct Load {
    pub particle: u64,
    pub force: Vec3,
    pub from: f64,
}

/// What the scene fixed for the whole run.
#[derive(Clone, Debug)]
pub struct DemModel {
    pub dt: f64,
    pub gravity: Vec3,
    pub domain: Aabb,
    pub materials: Vec<Material>,
    pub table: PairTable,
    pub contact: ContactModel,
    /// The rolling model that runs (None when every rolling friction is zero).
    pub rolling: RollingModel,
    pub walls: Vec<Wall>,
    /// Verlet skin (m).
    pub skin: f64,
    pub loads: Vec<Load>,
    pub pour: Option<PourSpec>,
    /// Drag is applied implicitly by the integrator (semi-implicit coupling).
    pub implicit_drag: bool,
}

impl DemModel {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        dt: f64,
        gravity: Vec3,
        domain: Aabb,
        materials: Vec<Material>,
        contact: ContactModel,
        rolling: RollingModel,
        walls: Vec<Wall>,
        skin: f64,
        loads: Vec<Load>,
        pour: Option<PourSpec>,
    ) -> Self {
        let table = PairTable::new(&materials);
        let any_rolling = materials.iter().any(|m| m.rolling_friction > 0.0);
        Self {
            dt,
            gravity,
            domain,
            table,
            materials,
            contact,
            rolling: if any_rolling {
                rolling
            } else {
                RollingModel::None
            },
            walls,
            skin,
            loads,
            pour,
            implicit_drag: false,
        }
    }

    /// The models that run, for `summary.json`.
    pub fn modules(&self) -> Vec<String> {
        let mut m = vec![
            "dem".to_string(),
            format!("contact:{}", self.contact.name()),
            "integrator:velocity_verlet".to_string(),
            "neighbours:verlet_cells".to_string(),
        ];
        if self.rolling != RollingModel::None {
            m.push(format!("rolling:{}", self.rolling.name()));
        }
        if !self.walls.is_empty() {
            m.push("walls".into());
        }
        if self.pour.is_some() {
            m.push("insertion:pour".into());
        }
        if !self.loads.is_empty() {
            m.push("loads".into());
        }
        m
    }
}

/// Everything that evolves during a run.
#[derive(Clone, Debug)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct DemState {
    pub particles: Particles,
    pub neighbours: NeighbourList,
    pub forces: ForceBuffers,
    pub time: f64,
    /// Time of step 0 (non-zero for a resumed run).
    pub start_time: f64,
    pub steps: u64,
    pub removed: u64,
    pub pour: Option<PourState>,
    load_index: Vec<Option<usize>>,
    initialised: bool,
    /// Wall seconds of the steps so far, by phase (not saved: a resumed run counts anew).
    #[cfg_attr(feature = "serde", serde(skip))]
    pub phases: Phases,
}

impl DemState {
    pub fn new(model: &DemModel, initial: &[ParticleInit]) -> Self {
        let mut particles = Particles::default();
        for p in initial {
            particles.push(p, model.materials[p.material].density);
        }
        let first_id = initial.iter().map(|p| p.id + 1).max().unwrap_or(0);
        Self {
            particles,
            neighbours: NeighbourList::new(model.skin, model.rolling == RollingModel::Epsd),
            forces: ForceBuffers::default(),
            time: 0.0,
            start_time: 0.0,
            steps: 0,
            removed: 0,
            pour: model.pour.as_ref().map(|s| PourState::new(s, first_id)),
            load_index: Vec::new(),
            initialised: false,
            phases: Phases::default(),
        }
    }

    /// Index of each particle id.
    pub fn index_of(&self) -> HashMap<u64, usize> {
        self.particles
            .id
            .iter()
            .enumerate()
            .map(|(k, &id)| (id, k))
            .collect()
    }

    pub fn energy(&self, model: &DemModel) -> Energy {
        energy(
            &self.particles,
            &model.gravity,
            &self.neighbours,
            &self.forces,
            &model.contact,
            &model.table,
            &model.walls,
        )
    }

    /// Particle-particle contacts (overlap > 0) of the last force evaluation.
    pub fn pair_contacts(&self) -> usize {
        let l = &self.neighbours.lists;
        (0..l.pair_count())
            .filter(|&k| {
                l.touching[k] != 0 && self.forces.pair(l, k).is_some_and(|f| f.overlap > 0.0)
            })
            .count()
    }

    /// Bytes held by the particles, the neighbour lists and the force buffers.
    pub fn memory_bytes(&self) -> usize {
        self.particles.memory_bytes() + self.neighbours.memory_bytes() + self.forces.memory_bytes()
    }

    /// Contacts of the last force evaluation.
    pub fn contacts(&self, model: &DemModel) -> Vec<ContactRecord> {
        let p = &self.particles;
        let l = &self.neighbours.lists;
        let mut out = Vec::new();
        for (k, i, j) in l.pairs() {
            let Some(f) = self.forces.pair(l, k) else {
                continue;
            };
            if l.touching[k] != 0 && f.overlap > 0.0 {
                let n = (p.pos[i] - p.pos[j]).normalize();
                out.push(ContactRecord {
                    i: p.id[i],
                    j: Some(p.id[j]),
                    wall: None,
                    force: f.force,
                    normal: n,
                    point: p.pos[i] - (p.radius[i] - 0.5 * f.overlap) * n,
                });
            }
        }
        for (k, i, w) in l.wall_pairs() {
            let f = &self.forces.walls[k];
            if l.wall_touching[k] != 0 && f.overlap > 0.0 {
                let (_, n) = model.walls[w]
                    .distance(&p.pos[i], p.radius[i])
                    .unwrap_or((0.0, Vec3::z()));
                out.push(ContactRecord {
                    i: p.id[i],
                    j: None,
                    wall: Some(model.walls[w].source),
                    force: f.force,
                    normal: n,
                    point: p.pos[i] - (p.radius[i] - 0.5 * f.overlap) * n,
                });
            }
        }
        out
    }
}

/// One contact for output: force on particle `i`, unit normal (towards i), contact point;
/// `wall` is the index of the wall in the scene's list.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactRecord {
    pub i: u64,
    pub j: Option<u64>,
    pub wall: Option<usize>,
    pub force: Vec3,
    pub normal: Vec3,
    pub point: Vec3,
}

fn rebuild(model: &DemModel, state: &mut DemState) {
    let start = Instant::now();
    state.neighbours.rebuild(
        &mut state.particles,
        &model.walls,
        &model.domain,
        &mut state.phases,
    );
    state.phases.add(Phase::Lists, start);
    if !model.loads.is_empty() {
        let index = state.index_of();
        state.load_index = model
            .loads
            .iter()
            .map(|l| index.get(&l.particle).copied())
            .collect();
    }
}

/// Contact forces (and the closing half kick when `kick`: only without loads, which are
/// added after the contact forces).
fn compute_forces(model: &DemModel, state: &mut DemState, kick: bool) {
    fn run<L: ContactLaw, R: RollingLaw>(
        law: &L,
        rolling: &R,
        model: &DemModel,
        s: &mut DemState,
        kick: bool,
    ) {
        let ctx = ForceContext {
            law,
            rolling,
            table: model.table.view(),
            walls: &model.walls,
            dt: model.dt,
            gravity: model.gravity,
        };
        evaluate(
            &ctx,
            &mut s.particles,
            &mut s.neighbours,
            &mut s.forces,
            kick,
            &mut s.phases,
        );
    }
    let k = kick && model.loads.is_empty();
    match (&model.contact, model.rolling) {
        (ContactModel::Hertz(l), RollingModel::None) => run(l, &NoRolling, model, state, k),
        (ContactModel::Hertz(l), RollingModel::ConstantTorque) => {
            run(l, &ConstantTorque, model, state, k)
        }
        (ContactModel::Hertz(l), RollingModel::Epsd) => run(l, &Epsd, model, state, k),
        (ContactModel::Hooke(l), RollingModel::None) => run(l, &NoRolling, model, state, k),
        (ContactModel::Hooke(l), RollingModel::ConstantTorque) => {
            run(l, &ConstantTorque, model, state, k)
        }
        (ContactModel::Hooke(l), RollingModel::Epsd) => run(l, &Epsd, model, state, k),
    }
    let p = &mut state.particles;
    for (load, idx) in model.loads.iter().zip(&state.load_index) {
        if let Some(i) = idx {
            if state.time + 1e-12 >= load.from {
                p.force[*i] += load.force;
            }
        }
    }
    if kick && !k {
        integrator::kick(p, model.dt);
    }
}

/// Rebuilds the neighbour lists now (the particles are put in cell order); the forces must
/// be evaluated again before they are read ([`evaluate_forces`]). For benchmarks: steps
/// rebuild by themselves when needed.
pub fn rebuild_lists(model: &DemModel, state: &mut DemState) {
    rebuild(model, state);
}

/// Evaluates the forces at the current positions (no integration). For benchmarks.
pub fn evaluate_forces(model: &DemModel, state: &mut DemState) {
    compute_forces(model, state, false);
}

/// Brings a fresh state to the start of stepping: lists built, forces evaluated.
pub fn initialise(model: &DemModel, state: &mut DemState) {
    if !state.initialised {
        insert_and_remove(model, state, None);
        rebuild(model, state);
        compute_forces(model, state, false);
        state.initialised = true;
    }
}

/// Removes particles outside the domain and inserts what a pour owes; true if any changed.
/// `outside`: whether a particle is outside, when the drift found out (else looked up).
fn insert_and_remove(model: &DemModel, state: &mut DemState, outside: Option<bool>) -> bool {
    let mut changed = false;
    let p = &mut state.particles;
    if outside.unwrap_or_else(|| p.pos.iter().any(|x| !model.domain.contains(x))) {
        let keep: Vec<bool> = p.pos.iter().map(|x| model.domain.contains(x)).collect();
        state.removed += keep.iter().filter(|k| !**k).count() as u64;
        p.retain(&keep);
        changed = true;
    }
    if let (Some(spec), Some(pour)) = (&model.pour, &mut state.pour) {
        let density = model.materials[spec.material].density;
        if pour.insert(spec, state.time, p, density) > 0 {
            changed = true;
        }
    }
    changed
}

/// Advances the state by one DEM step of `model.dt`.
pub fn step(model: &DemModel, state: &mut DemState) {
    initialise(model, state);
    let start = Instant::now();
    let (p, nl, domain) = (&mut state.particles, &state.neighbours, &model.domain);
    let drift = if model.implicit_drag {
        kick_drag_drift(p, model.dt, nl, domain)
    } else {
        kick_drift(p, model.dt, nl, domain)
    };
    state.phases.add(Phase::Drift, start);
    state.steps += 1;
    // Time from the step count: no drift from summing dt.
    state.time = state.start_time + state.steps as f64 * model.dt;
    let changed = insert_and_remove(model, state, Some(drift.outside));
    if changed || drift.moved_too_far {
        rebuild(model, state);
    }
    if model.implicit_drag {
        compute_forces(model, state, false);
        kick_drag(&mut state.particles, model.dt);
    } else {
        compute_forces(model, state, true);
    }
}

/// Sets the fluid force of every particle, keeping the total force of the last
/// evaluation consistent (the first half kick of the next step uses it).
pub fn set_fluid_forces(state: &mut DemState, fluid: &[Vec3]) {
    let p = &mut state.particles;
    for ((f, old), new) in p.force.iter_mut().zip(&mut p.fluid_force).zip(fluid) {
        *f += new - *old;
        *old = *new;
    }
}
