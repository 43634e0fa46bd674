//! Particle storage: a struct of arrays, hot loops read only what they need.

use crate::math::Vec3;

/// One particle as given by a scene or created by insertion.
#[derive(Clone, Debug, PartialEq)]
pub struct ParticleInit {
    pub id: u64,
    pub position: Vec3,
    pub velocity: Vec3,
    pub angular_velocity: Vec3,
    /// Diameter in m.
    pub diameter: f64,
    /// Index into the material table.
    pub material: usize,
}

/// All particles, struct of arrays. Index `k` is the same particle in every array.
#[derive(Clone, Debug, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Particles {
    pub id: Vec<u64>,
    pub pos: Vec<Vec3>,
    pub vel: Vec<Vec3>,
    pub omega: Vec<Vec3>,
    pub force: Vec<Vec3>,
    pub torque: Vec<Vec3>,
    pub radius: Vec<f64>,
    pub mass: Vec<f64>,
    pub inv_mass: Vec<f64>,
    /// 1 / (2/5 m r^2), solid sphere.
    pub inv_inertia: Vec<f64>,
    pub material: Vec<u16>,
    /// Contacts (particle and wall) of the last force evaluation: rolling resistance shares
    /// its stopping torque among them.
    pub contacts: Vec<u32>,
    /// Fluid force held between exchanges (N): buoyancy, and drag when explicit. Zero in a
    /// dry scene.
    pub fluid_force: Vec<Vec3>,
    /// Semi-implicit drag: coefficient beta (N s/m) and the fluid velocity (m/s) it pulls
    /// towards; the integrator applies beta (u_f - v) implicitly in v.
    pub drag_beta: Vec<f64>,
    pub drag_u: Vec<Vec3>,
}

impl Particles {
    pub fn len(&self) -> usize {
        self.id.len()
    }

    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    /// Appends a particle of the given density (kg/m^3).
    pub fn push(&mut self, p: &ParticleInit, density: f64) {
        let r = 0.5 * p.diameter;
        let mass = density * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
        let inertia = 0.4 * mass * r * r;
        self.id.push(p.id);
        self.pos.push(p.position);
        self.vel.push(p.velocity);
        self.omega.push(p.angular_velocity);
        self.force.push(Vec3::zeros());
        self.torque.push(Vec3::zeros());
        self.radius.push(r);
        self.mass.push(mass);
        self.inv_mass.push(1.0 / mass);
        self.inv_inertia.push(1.0 / inertia);
        self.material.push(p.material as u16);
        self.contacts.push(0);
        self.fluid_force.push(Vec3::zeros());
        self.drag_beta.push(0.0);
        self.drag_u.push(Vec3::zeros());
    }

    /// Removes the particles whose `keep` flag is false, keeping the order of the rest.
    pub fn retain(&mut self, keep: &[bool]) {
        fn filter<T: Copy>(v: &mut Vec<T>, keep: &[bool]) {
            let mut k = 0;
            v.retain(|_| {
                let r = keep[k];
                k += 1;
                r
            });
        }
        filter(&mut self.id, keep);
        filter(&mut self.pos, keep);
        filter(&mut self.vel, keep);
        filter(&mut self.omega, keep);
        filter(&mut self.force, keep);
        filter(&mut self.torque, keep);
        filter(&mut self.radius, keep);
        filter(&mut self.mass, keep);
        filter(&mut self.inv_mass, keep);
        filter(&mut self.inv_inertia, keep);
        filter(&mut self.material, keep);
        filter(&mut self.contacts, keep);
        filter(&mut self.fluid_force, keep);
        filter(&mut self.drag_beta, keep);
        filter(&mut self.drag_u, keep);
    }

    /// Reorders every array by `order` (new index k holds old index order[k]).
    pub fn permute(&mut self, order: &[u32]) {
        fn apply<T: Copy>(v: &mut Vec<T>, order: &[u32]) {
            let old = std::mem::take(v);
            v.extend(order.iter().map(|&k| old[k as usize]));
        }
        apply(&mut self.id, order);
        apply(&mut self.pos, order);
        apply(&mut self.vel, order);
        apply(&mut self.omega, order);
        apply(&mut self.force, order);
        apply(&mut self.torque, order);
        apply(&mut self.radius, order);
        apply(&mut self.mass, order);
        apply(&mut self.inv_mass, order);
        apply(&mut self.inv_inertia, order);
        apply(&mut self.material, order);
        apply(&mut self.contacts, order);
        apply(&mut self.fluid_force, order);
        apply(&mut self.drag_beta, order);
        apply(&mut self.drag_u, order);
    }

    pub fn max_radius(&self) -> f64 {
        self.radius.iter().cloned().fold(0.0, f64::max)
    }
}

/// Bytes allocated by a vector.
pub fn vec_bytes<T>(v: &Vec<T>) -> usize {
    v.capacity() * std::mem::size_of::<T>()
}

impl Particles {
    /// Bytes allocated by every array.
    pub fn memory_bytes(&self) -> usize {
        vec_bytes(&self.id)
            + vec_bytes(&self.pos)
            + vec_bytes(&self.vel)
            + vec_bytes(&self.omega)
            + vec_bytes(&self.force)
            + vec_bytes(&self.torque)
            + vec_bytes(&self.radius)
            + vec_bytes(&self.mass)
            + vec_bytes(&self.inv_mass)
            + vec_bytes(&self.inv_inertia)
            + vec_bytes(&self.material)
            + vec_bytes(&self.contacts)
            + vec_bytes(&self.fluid_force)
            + vec_bytes(&self.drag_beta)
            + vec_bytes(&self.drag_u)
    }
}
