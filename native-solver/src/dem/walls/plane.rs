//! One-sided infinite plane through `point` with unit `normal` pointing into the space
//! where particles live. A particle whose centre lies behind the plane by more than its
//! radius has passed it and is ignored (it leaves the domain and is removed).

use crate::math::Vec3;

#[derive(Clone, Debug, PartialEq)]
pub struct Plane {
    pub point: Vec3,
    pub normal: Vec3,
}

impl Plane {
    pub fn new(point: Vec3, normal: Vec3) -> Self {
        Self {
            point,
            normal: normal.normalize(),
        }
    }

    #[inline]
    pub fn distance(&self, p: &Vec3, reach: f64) -> Option<(f64, Vec3)> {
        let d = (p - self.point).dot(&self.normal);
        if d < -reach {
            None
        } else {
            // A centre slightly behind the plane still gets pushed back out.
            Some((d, self.normal))
        }
    }
}
