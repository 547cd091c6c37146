//! The 2D coupling: rapier2d and parry2d.

crate::world::rapier_world!(rapier2d, 2, shapes2);

use crate::shapes2;

/// Perimeter bound of a shape (see `RigidWorld::surface_bound`).
fn surface_bound(shape: &dyn rapier2d::parry::shape::Shape) -> f64 {
    if let Some(p) = shape.as_polyline() {
        return p.segments().map(|s| s.length() as f64).sum();
    }
    let e = shape.compute_local_aabb().extents();
    2.0 * (e.x as f64 + e.y as f64)
}

fn angular_to_3(w: f32) -> Vector3<f64> {
    Vector3::new(0.0, 0.0, w as f64)
}

fn angular_from_3(w: &Vector3<f64>) -> f32 {
    w.z as f32
}

/// `I ω` about the centre of mass (along z).
fn spin(rb: &RigidBody) -> Vector3<f64> {
    let inertia = rb.mass_properties().local_mprops.principal_inertia() as f64;
    Vector3::new(0.0, 0.0, inertia * rb.angvel() as f64)
}

/// The rotation of a 2x2 rotation matrix.
fn rotation_from(m: &nalgebra::Matrix2<f64>) -> Rotation {
    Rotation::from_angle(m[(1, 0)].atan2(m[(0, 0)]) as f32)
}

/// The inverse of the body's moment of inertia, on `zz`.
fn inverse_inertia(rb: &RigidBody) -> nalgebra::Matrix3<f64> {
    let inertia = rb.mass_properties().local_mprops.principal_inertia() as f64;
    let mut m = nalgebra::Matrix3::zeros();
    if inertia > 0.0 {
        m[(2, 2)] = 1.0 / inertia;
    }
    m
}
