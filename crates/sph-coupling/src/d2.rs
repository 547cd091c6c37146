//! The 2D coupling: rapier2d and parry2d.

crate::world::rapier_world!(rapier2d, 2, shapes2);

use crate::shapes2;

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
