//! Small geometric helpers shared by the DEM modules.

/// A 3-vector of `f64` (positions in m, velocities in m/s, forces in N).
pub type Vec3 = nalgebra::Vector3<f64>;

/// An axis-aligned box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    pub min: Vec3,
    pub max: Vec3,
}

impl Aabb {
    pub fn new(min: Vec3, max: Vec3) -> Self {
        Self { min, max }
    }

    /// Is `p` inside (or on) the box? A NaN position is outside. Every comparison is made
    /// (no early exit), so that loops over many points vectorise.
    #[inline(always)]
    pub fn contains(&self, p: &Vec3) -> bool {
        (0..3).fold(true, |inside, k| {
            inside & (p[k] >= self.min[k]) & (p[k] <= self.max[k])
        })
    }

    pub fn extent(&self) -> Vec3 {
        self.max - self.min
    }
}

/// Any unit vector perpendicular to `a` (which must be a unit vector).
pub fn perpendicular(a: &Vec3) -> Vec3 {
    let helper = if a.x.abs() < 0.9 {
        Vec3::x()
    } else {
        Vec3::y()
    };
    a.cross(&helper).normalize()
}
