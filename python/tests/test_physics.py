"""Physics from Python: the hydrostatic tank's pressure profile, computed from the arrays."""

import numpy as np

import splashdown as sd

G = 9.81


def test_hydrostatic_pressure_follows_rho0_g_depth(scenes):
    scene = sd.Scene.load(scenes / "hydrostatic_2d.toml").set(solver="pcisph")
    sim = sd.Simulation(scene)
    d, rho0 = scene["spacing"], scene["rest_density"]
    height = scene["fluid"][0]["max"][1] - scene["fluid"][0]["min"][1]
    end = scene["run"]["end_time"]
    # After the 0.3 s gravity ramp and settling, average each particle's pressure (rows
    # follow particle ids, so arrays of different steps add up row by row) over the last
    # 0.5 s, as the Rust test does.
    p_sum, samples, ke_peak = np.zeros(sim.fluid_count), 0, 0.0
    while sim.time < end:
        stats = sim.step()
        ke_peak = max(ke_peak, stats["kinetic_energy"])
        assert stats["escaped_particles"] == 0 and stats["penetrating_particles"] == 0
        if sim.time > end - 0.5:
            p_sum += sim.pressures
            samples += 1
    p = p_sum / samples
    x = sim.positions
    top = x[:, 1].max() + 0.5 * d
    depth = top - x[:, 1]
    (lo_x, hi_x), lo_y = (scene["container"][0]["min"][0], scene["container"][0]["max"][0]), scene["container"][0]["min"][1]
    wall_dist = np.minimum.reduce([x[:, 0] - lo_x, hi_x - x[:, 0], x[:, 1] - lo_y])
    # Interior: 4 spacings from the walls and below the free surface's partly filled
    # supports (the near-wall overpressure that balances eq. 16's one-sided wall force
    # relaxes over two supports; the Rust test checks the wall rows' densities).
    interior = (wall_dist > 4 * d) & (depth > 4 * d)
    error = np.abs(p[interior] - rho0 * G * depth[interior]).mean() / (rho0 * G * height)
    # 2% of rho0 g H, the Rust test's bound: the lattice-sum error of the symmetric SPH
    # pressure gradient at h = d is about 1.3%, plus what is left of the settling.
    assert error < 0.02, f"interior pressure error {error:.4f} of rho0 g H"
    assert abs(top - height) < d, f"column height {top:.4f} vs {height}"
    # PCISPH holds every particle's density within its target eta of rho0.
    eta = sim.scene["pcisph"]["eta"]
    assert np.abs(sim.densities / rho0 - 1.0).max() < eta * 1.05
    assert sim.stats["kinetic_energy"] < 0.2 * ke_peak


def test_dfsph_holds_its_mean_density_bound_from_python(scenes):
    # DFSPH from a scene dict: both solves run every step (at least their minima: one
    # divergence-free iteration and two constant-density ones), and each converged step leaves
    # the next one's measured mean compression below 1.05 eta (the linearisation's miss,
    # as in the Rust tests).
    scene = sd.Scene.load(scenes / "dam_break_2d.toml").set(solver="dfsph", dfsph={"eta": 0.01})
    sim = sd.Simulation(scene)
    promised, capped = False, 0
    for _ in range(150):
        stats = sim.step()
        assert stats["divergence_iterations"] >= 1 and stats["iterations"] >= 2
        if promised:
            assert stats["mean_density_error"] < 1.05 * 0.01, stats
        # A step whose solve stopped at its cap with the error unmet says so, and promises
        # nothing; the summary counts those steps.
        cap = scene["dfsph"].get("max_iterations", 100)
        if stats["iterations"] >= cap and stats["solver_density_error"] >= 0.01:
            assert stats["capped"], stats
        capped += stats["capped"]
        promised = not stats["capped"]
    assert sim.summary()["capped_steps"] == capped
