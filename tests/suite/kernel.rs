//! The cubic spline kernel (eqs. 5-6) and the consistency diagnostics (eqs. 11-12).

use splashdown::core::diagnostics::consistency;
use splashdown::core::{CubicSpline, SimulationBuilder, Vector};

/// ∫W dV = 1 (eq. 5) by the midpoint rule on a grid 200 cells across the support. The
/// rule's error for a C² kernel at this resolution is far below 1e-4.
#[test]
fn kernel_is_normalised_in_2d_and_3d() {
    let h = 0.7;
    let k2 = CubicSpline::<f64, 2>::new(h);
    let n = 200;
    let dx = 2.0 * k2.support() / n as f64;
    let mut s2 = 0.0;
    for i in 0..n {
        for j in 0..n {
            let r = Vector::<f64, 2>::new(
                -k2.support() + (i as f64 + 0.5) * dx,
                -k2.support() + (j as f64 + 0.5) * dx,
            );
            s2 += k2.w(&r) * dx * dx;
        }
    }
    assert!((s2 - 1.0).abs() < 1e-4, "2D integral {s2}");

    let k3 = CubicSpline::<f64, 3>::new(h);
    let n = 100;
    let dx = 2.0 * k3.support() / n as f64;
    let mut s3 = 0.0;
    for i in 0..n {
        for j in 0..n {
            for l in 0..n {
                let c = |m: usize| -k3.support() + (m as f64 + 0.5) * dx;
                s3 += k3.w(&Vector::<f64, 3>::new(c(i), c(j), c(l))) * dx * dx * dx;
            }
        }
    }
    assert!((s3 - 1.0).abs() < 1e-3, "3D integral {s3}");
}

/// W is even and ∇W odd (eq. 6), ∇W matches a central difference of W, and W vanishes at
/// and beyond the support radius.
#[test]
fn kernel_symmetry_and_gradient() {
    let k = CubicSpline::<f64, 3>::new(0.1);
    for r in [
        Vector::<f64, 3>::new(0.03, -0.05, 0.07),
        Vector::<f64, 3>::new(0.12, 0.01, 0.0),
        Vector::<f64, 3>::new(0.0, 0.0, 0.15),
    ] {
        assert_eq!(k.w(&r), k.w(&-r));
        assert_eq!(k.grad_w(&r), -k.grad_w(&-r));
        let e = 1e-6;
        for a in 0..3 {
            let mut dr = Vector::<f64, 3>::zeros();
            dr[a] = e;
            let fd = (k.w(&(r + dr)) - k.w(&(r - dr))) / (2.0 * e);
            assert!(
                (fd - k.grad_w(&r)[a]).abs() < 1e-6 * k.w_of_distance(0.0) / 0.1,
                "axis {a}: {fd} vs {}",
                k.grad_w(&r)[a]
            );
        }
    }
    assert_eq!(k.w_of_distance(k.support()), 0.0);
    assert_eq!(k.w_of_distance(1.5 * k.support()), 0.0);
    assert_eq!(
        k.grad_w(&Vector::<f64, 3>::zeros()),
        Vector::<f64, 3>::zeros()
    );
}

/// Inside a full lattice (fluid only, no walls) the interpolant is consistent: e0 (eq. 11)
/// is the lattice-sum error of the cubic spline at h = d (computed by hand: 0.08% in 2D) and
/// e1 (eq. 12) vanishes by the lattice's point symmetry.
#[test]
fn consistency_inside_a_full_lattice() {
    let d = 0.1;
    let sim = SimulationBuilder::<f64, 2>::new(d, 1000.0)
        .gravity(Vector::zeros())
        .fluid_block(
            Vector::<f64, 2>::new(0.0, 0.0),
            Vector::<f64, 2>::new(2.0, 2.0),
        )
        .build()
        .unwrap();
    let (e0, e1) = consistency(&sim);
    let f = sim.fluid();
    let mut checked = 0;
    for i in 0..f.len() {
        let x = f.positions[i];
        if (0.5..=1.5).contains(&x[0]) && (0.5..=1.5).contains(&x[1]) {
            assert!(e0[i] < 2e-3, "e0 = {} at {:?}", e0[i], x);
            assert!(e1[i] < 1e-9 * d, "e1 = {} at {:?}", e1[i], x);
            checked += 1;
        }
    }
    assert!(checked > 50);
    // At a free edge the deficiency shows: e0 an order of magnitude above the interior bound
    // (the volumes m_j/ρ_j use the edge's own deficient densities, which renormalises the
    // sum in part, so e0 stays at a few percent: 3.0% measured) and e1 a sizeable fraction of
    // the spacing (0.16 d measured; zero by symmetry inside).
    let edge = (0..f.len())
        .find(|&i| f.positions[i][1] < d && (0.9..1.1).contains(&f.positions[i][0]))
        .unwrap();
    assert!(
        e0[edge] > 0.02 && e1[edge] > 0.1 * d,
        "edge e0 {} e1 {}",
        e0[edge],
        e1[edge]
    );
}
