//! The 3D coupling: rapier3d and parry3d.

crate::world::rapier_world!(rapier3d, 3, shapes3);

use crate::shapes3;

/// Area bound of a shape (see `RigidWorld::surface_bound`).
fn surface_bound(shape: &dyn rapier3d::parry::shape::Shape) -> f64 {
    if let Some(m) = shape.as_trimesh() {
        return m.triangles().map(|t| t.area() as f64).sum();
    }
    let e = shape.compute_local_aabb().extents();
    let (x, y, z) = (e.x as f64, e.y as f64, e.z as f64);
    2.0 * (x * y + y * z + z * x)
}

fn angular_to_3(w: Vector) -> Vector3<f64> {
    na(w)
}

fn angular_from_3(w: &Vector3<f64>) -> Vector {
    glam(w)
}

/// `I ω` about the centre of mass, with the world inertia `R I_local Rᵀ`.
fn spin(rb: &RigidBody) -> Vector3<f64> {
    let mprops = &rb.mass_properties().local_mprops;
    let local = mprops.reconstruct_inertia_matrix();
    let w_local = rb.rotation().inverse() * rb.angvel();
    na(*rb.rotation() * (local * w_local))
}

/// The rotation of a 3x3 rotation matrix.
fn rotation_from(m: &nalgebra::Matrix3<f64>) -> Rotation {
    let q = nalgebra::UnitQuaternion::from_rotation_matrix(
        &nalgebra::Rotation3::from_matrix_unchecked(*m),
    );
    Rotation::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32).normalize()
}

/// `(R I_local Rᵀ)⁻¹`, zero if the inertia is singular.
fn inverse_inertia(rb: &RigidBody) -> nalgebra::Matrix3<f64> {
    let local = rb
        .mass_properties()
        .local_mprops
        .reconstruct_inertia_matrix();
    let rot = *rb.rotation();
    let world = nalgebra::Matrix3::from_fn(|r, c| {
        let mut e = Vector::ZERO;
        e[c] = 1.0;
        na(rot * (local * (rot.inverse() * e)))[r]
    });
    world.try_inverse().unwrap_or_else(nalgebra::Matrix3::zeros)
}
