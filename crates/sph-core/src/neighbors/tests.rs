//! The search against brute force, and its invariants.

use super::*;

fn sorted_pairs<const D: usize>(
    nb: &NeighborSearch<f64, D>,
    n: usize,
) -> Vec<(usize, usize, bool)> {
    let mut out = Vec::new();
    for i in 0..n {
        let nbr = nb.of(i);
        out.extend(nbr.fluid.index.iter().map(|&j| (i, j as usize, false)));
        out.extend(nbr.boundary.index.iter().map(|&b| (i, b as usize, true)));
    }
    out.sort_unstable();
    out
}

/// Uniform numbers in [0, 1) from a linear congruential generator seeded with `seed`.
pub(crate) fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
    move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// In 3D, where the sweep skips the neighbour cells beyond the support particle by
/// particle, both the fresh search and the candidate lists find exactly the pairs of
/// a brute-force test of every pair, with and without a periodic axis.
#[test]
fn search_3d_matches_brute_force() {
    for periodic in [
        Periodic::<f64, 3>::default(),
        Periodic::default().with_axis(1, 0.0, 0.2),
    ] {
        let kernel = CubicSpline::<f64, 3>::new(0.01);
        let mut rnd = uniform(11);
        let x: Vec<Vector<f64, 3>> = (0..4000)
            .map(|_| Vector::<f64, 3>::new(rnd() * 0.2, rnd() * 0.2, rnd() * 0.1))
            .collect();
        let xb: Vec<Vector<f64, 3>> = (0..400)
            .map(|k| Vector::<f64, 3>::new((k % 20) as f64 * 0.01, (k / 20) as f64 * 0.01, -0.005))
            .collect();
        let r2 = kernel.support_sq();
        let mut brute = Vec::new();
        for (i, xi) in x.iter().enumerate() {
            for (j, xj) in x.iter().enumerate() {
                if i != j && periodic.image(xi - xj).norm_squared() < r2 {
                    brute.push((i, j, false));
                }
            }
            for (b, p) in xb.iter().enumerate() {
                if periodic.image(xi - p).norm_squared() < r2 {
                    brute.push((i, b, true));
                }
            }
        }
        brute.sort_unstable();
        for skin in [0.0, 0.003] {
            let mut nb = NeighborSearch::<f64, 3>::default();
            nb.set_periodic(periodic);
            nb.index_boundary(&xb, &kernel, skin);
            nb.update(&x, &xb, &kernel, skin);
            assert_eq!(sorted_pairs(&nb, x.len()), brute, "skin {skin}");
        }
    }
}

/// Reused candidate lists give exactly the pairs of a fresh (skinless) search, also
/// after the particles moved (less than half the skin), and are rebuilt once one moved
/// further; with and without a periodic axis.
#[test]
fn verlet_lists_match_fresh_search() {
    verlet_lists_match_fresh_search_in(Periodic::default());
    verlet_lists_match_fresh_search_in(Periodic::default().with_axis(0, 0.0, 0.5));
}

fn verlet_lists_match_fresh_search_in(periodic: Periodic<f64, 2>) {
    let kernel = CubicSpline::<f64, 2>::new(0.01);
    let mut rnd = uniform(7);
    let mut x: Vec<Vector<f64, 2>> = (0..3000)
        .map(|_| Vector::<f64, 2>::new(rnd() * 0.5, rnd() * 0.5))
        .collect();
    let xb: Vec<Vector<f64, 2>> = (0..100)
        .map(|k| Vector::<f64, 2>::new(k as f64 * 0.005, -0.005))
        .collect();
    let skin = 0.003;
    let mut lists = NeighborSearch::<f64, 2>::default();
    lists.set_periodic(periodic);
    lists.index_boundary(&xb, &kernel, skin);
    lists.update(&x, &xb, &kernel, skin);
    for round in 0..3 {
        for p in x.iter_mut() {
            *p += Vector::<f64, 2>::new(rnd() - 0.5, rnd() - 0.5) * (0.5 * skin);
            periodic.wrap(p);
        }
        let due = lists.rebuild_due(&x, &xb, skin);
        lists.update(&x, &xb, &kernel, skin);
        let mut fresh = NeighborSearch::<f64, 2>::default();
        fresh.set_periodic(periodic);
        fresh.index_boundary(&xb, &kernel, 0.0);
        fresh.update(&x, &xb, &kernel, 0.0);
        assert_eq!(
            sorted_pairs(&lists, x.len()),
            sorted_pairs(&fresh, x.len()),
            "round {round}, rebuilt: {due}"
        );
    }
    // Moving one particle beyond half the skin forces a rebuild.
    x[0] += Vector::<f64, 2>::new(0.6 * skin, 0.0);
    assert!(lists.rebuild_due(&x, &xb, skin));
}
