//! Bodies inside the PCISPH and DFSPH pressure solves (strong coupling, `sph_core::rigid`): boxes lighter
//! than the water, released from rest fully submerged, rise, surface and float, where the
//! explicit (weak) coupling goes unstable under PCISPH (WCSPH's short steps keep it stable:
//! its twins float too).

/// A 2:1 box (0.16 x 0.08 m, 16 x 8 spacings) of density `ratio ρ0`, carved 0.18 m deep into
/// a 0.3 m column in a 0.6 m tank, released at rest.
fn light_box_scene(ratio: f64, mode: &str, solver: &str) -> splashdown::Scene {
    light_box_scene_at(ratio, mode, solver, 0.01)
}

/// The same at particle spacing `spacing` (m).
fn light_box_scene_at(ratio: f64, mode: &str, solver: &str, spacing: f64) -> splashdown::Scene {
    let text = format!(
        "dimension = 2\nspacing = {spacing}\nsound_speed = 25.0\nviscosity = 0.05\nsolver = \"{solver}\"\n\
         gravity_ramp = 0.2\n[coupling]\nmode = \"{mode}\"\n\
         [[container]]\nmin = [0.0, 0.0]\nmax = [0.6, 0.5]\n[[fluid]]\nmin = [0.0, 0.0]\nmax = [0.6, 0.3]\n\
         [[body]]\nname = \"box\"\nshape = \"cuboid\"\nhalf_extents = [0.08, 0.04]\nposition = [0.3, 0.12]\n\
         density = {}\ncarve = true\n",
        1000.0 * ratio
    );
    splashdown::Scene::from_toml_str(&text, "light box").unwrap()
}

struct Outcome {
    error: Option<String>,
    /// Mean draft over the last second over the draft Archimedes gives the box together
    /// with the water resting on its top, minus one (the draft read from the filled level).
    draft_error: f64,
    /// The same from the zero-pressure level.
    zero_pressure_error: f64,
    /// The same from the undisturbed level far from the body (the top particles).
    top_error: f64,
    /// Archimedes' draft of the box with the water on its top, mean over the last second, in
    /// spacings: the offsets in spacings are the errors times this, not times the box's
    /// own draft (the water on top adds about half a spacing to it).
    loaded_draft_in_d: f64,
    /// The standard deviation of the draft over the window, from the filled level, in
    /// spacings: the heave left in it.
    heave_in_d: f64,
    /// Where the fluid rests against a rectangle, mean over the window, in spacings
    /// ([`Gaps`]); NaN for a disc.
    gaps: Gaps,
    capped_after_release: u64,
    nan: bool,
}

/// The constant-density iteration's cap of the scene's solver (PCISPH's for WCSPH, which
/// never iterates).
fn iteration_cap(scene: &splashdown::Scene) -> u32 {
    if splashdown::scene::name_of(&scene.solver) == "dfsph" {
        scene.dfsph.max_iterations
    } else {
        scene.pcisph.max_iterations
    }
}

fn release(ratio: f64, mode: &str, solver: &str, end: f64) -> Outcome {
    release_scene(&light_box_scene(ratio, mode, solver), end, 1.0)
}

/// Steps `scene` (a light body released under water) to `end` and averages its drafts over
/// the last `window` seconds against Archimedes' draft of the body with the water resting
/// on it (`sph_study::water_on_body`: about 0.49 d of water, eight particles, on the
/// 16-spacing top of the light boxes at every ratio, which adds half a spacing to their
/// Archimedes draft; none on a disc).
fn release_scene(scene: &splashdown::Scene, end: f64, window: f64) -> Outcome {
    let ratio = scene.body[0].density.unwrap() / scene.rest_density;
    let (mode, solver) = (
        scene.coupling.mode.name(),
        splashdown::scene::name_of(&scene.solver),
    );
    let scene = scene.clone();
    let mut sim = splashdown::SceneSimulation::new(&scene).unwrap();
    let section = sph_study::Section::of(&scene.body[0], scene.dimension).unwrap();
    let body_mass = scene.rest_density * ratio * section.volume();
    let (mut sums, mut samples, mut capped) = ([0.0; 3], 0.0f64, 0);
    let (mut loaded_sum, mut filled_sum, mut filled_sq) = (0.0, 0.0, 0.0);
    let mut gaps = GapSums::default();
    let solver = solver.as_str();
    let cap = iteration_cap(&scene);
    let mut error = None;
    let mut nan = false;
    while sim.time() < end {
        if let Err(e) = sim.step() {
            error = Some(e.to_string());
            break;
        }
        let st = sim.stats();
        nan |= !st.kinetic_energy.is_finite();
        // After the release transient (the ramp and the rise: the bodies surface by 0.8 s).
        if sim.time() > 1.0 {
            capped += (st.iterations >= cap) as u64;
        }
        if sim.time() > end - window {
            // One reading of the surface serves the water on the body and the drafts.
            let surface = sph_study::free_surface(&sim, &scene);
            let (drafts, water) = surface.map_or((vec![f64::NAN; 3], 0.0), |s| {
                (
                    sph_study::drafts_from(&sim, &scene, &s),
                    sph_study::water_on_body(&sim, &scene, &s),
                )
            });
            let loaded = section.draft_holding((body_mass + water) / scene.rest_density);
            if let (
                sph_study::Section::Rectangle {
                    half_width,
                    half_height,
                },
                Some(s),
            ) = (section, surface)
            {
                gaps.add(&sim, &scene, [half_width, half_height], s.filled);
            }
            for (sum, draft) in sums.iter_mut().zip(&drafts) {
                *sum += draft / loaded;
            }
            loaded_sum += loaded;
            filled_sq += (drafts[0] / scene.spacing).powi(2);
            filled_sum += drafts[0] / scene.spacing;
            samples += 1.0;
        }
    }
    let samples = samples.max(1.0);
    let out = Outcome {
        error,
        draft_error: sums[0] / samples - 1.0,
        zero_pressure_error: sums[1] / samples - 1.0,
        top_error: sums[2] / samples - 1.0,
        loaded_draft_in_d: loaded_sum / samples / scene.spacing,
        heave_in_d: (filled_sq / samples - (filled_sum / samples).powi(2))
            .max(0.0)
            .sqrt(),
        gaps: gaps.means(),
        capped_after_release: capped,
        nan,
    };
    let own_draft = section.draft_holding(ratio * section.volume()) / scene.spacing;
    let off = |e: f64| format!("{:+.3} d ({:+.2}%)", e * out.loaded_draft_in_d, 100.0 * e);
    let g = out.gaps;
    let gaps = if g.floor.is_nan() {
        String::new()
    } else {
        format!(
            "; the first fluid row {:.3} d off the particles under the bottom, {:.3} d beside \
             the sides, {:.3} d off the floor's",
            g.under, g.beside, g.floor
        )
    };
    println!(
        "{solver} ratio {ratio} {mode}: t = {:.3}, error {:?}, Archimedes' draft {:.2} d \
         (the body's own {own_draft:.2} d, the water on it {:.2} d); draft off by {} from the \
         filled level, {} from the zero-pressure level, {} from the far level; capped steps \
         after 1 s {}, heave {:.3} d{gaps}",
        sim.time(),
        out.error,
        out.loaded_draft_in_d,
        out.loaded_draft_in_d - own_draft,
        off(out.draft_error),
        off(out.zero_pressure_error),
        off(out.top_error),
        out.capped_after_release,
        out.heave_in_d,
    );
    out
}

/// Where the fluid rests against the walls of a floating rectangle and of the tank: the
/// distance from the boundary particles to the first fluid row (those within 1.6 d of
/// them), in spacings. The particles sit `sph_coupling::SURFACE_INSET` = d/2 inside the
/// body's surface, so a first row 1.0 d off them ends its volume at the surface (the
/// hull the body's geometry gives); at `g` d the body displaces as if `g − 1` d larger on
/// that face. The tank's layer sits 0.61 d behind its faces (the rest gap, 1.11 d, less
/// d/2), where an unloaded first row rests.
#[derive(Clone, Copy, Debug)]
struct Gaps {
    /// Under the bottom, more than 2 d in from its corners.
    under: f64,
    /// Beside the sides, from the bottom to 1 d below the filled level.
    beside: f64,
    /// Above the floor, more than 4 d from the body and from the side walls.
    floor: f64,
}

#[derive(Default)]
struct GapSums([(f64, f64); 3]);

impl GapSums {
    /// Adds one frame of a 2D scene whose first body is a rectangle of `half` extents,
    /// the tank's filled level at `filled`.
    fn add(
        &mut self,
        sim: &splashdown::SceneSimulation,
        scene: &splashdown::Scene,
        half: [f64; 2],
        filled: f64,
    ) {
        let d = scene.spacing;
        let (Some(body), Some(tank)) = (sim.bodies().into_iter().next(), scene.container.first())
        else {
            return;
        };
        let (cx, cy, angle) = (body.position[0], body.position[1], body.rotation[0]);
        let (c, s) = (angle.cos(), angle.sin());
        let local = |x: &[f64]| {
            let (dx, dy) = (x[0] - cx, x[1] - cy);
            (c * dx + s * dy, c * dy - s * dx)
        };
        let (walls, _) = sim.boundary_loads();
        let hull: Vec<(f64, f64)> = walls
            .chunks(2)
            .map(local)
            .filter(|(u, v)| u.abs() < half[0] && v.abs() < half[1])
            .collect();
        let bottom = hull.iter().map(|q| q.1).fold(f64::MAX, f64::min);
        let side = hull.iter().map(|q| q.0.abs()).fold(0.0, f64::max);
        let (left, right) = (tank.min[0] + 4.0 * d, tank.max[0] - 4.0 * d);
        let floor = walls
            .chunks(2)
            .filter(|q| q[1] < tank.min[1] && q[0] > left && q[0] < right)
            .map(|q| q[1])
            .fold(f64::MIN, f64::max);
        let mut add = |k: usize, gap: f64| {
            if gap < 1.6 * d {
                self.0[k].0 += gap / d;
                self.0[k].1 += 1.0;
            }
        };
        for x in sim.field(splashdown::Field::Positions).chunks(2) {
            let (u, v) = local(x);
            if u.abs() < half[0] - 2.0 * d && v < bottom {
                add(0, bottom - v);
            }
            if u.abs() > side && v > -half[1] && x[1] < filled - d {
                add(1, u.abs() - side);
            }
            if (x[0] - cx).abs() > half[0] + 4.0 * d && x[0] > left && x[0] < right {
                add(2, x[1] - floor);
            }
        }
    }

    fn means(&self) -> Gaps {
        let m = |(sum, n): (f64, f64)| if n > 0.0 { sum / n } else { f64::NAN };
        Gaps {
            under: m(self.0[0]),
            beside: m(self.0[1]),
            floor: m(self.0[2]),
        }
    }
}

/// Density ratios 0.05-0.5 under PCISPH with strong coupling: no error, no NaN, no step at
/// the iteration cap after the rise, and the mean draft over the settled window
/// ([`SETTLED_RUN`]), read from the level the fluid's volume fills, against Archimedes'
/// draft with the water resting on the box counted, within 0.2 d. At d = 1 cm every ratio
/// floats about 0.1 d high (−0.10 d at 0.1 and 0.5, −0.16 d at 0.05, docs/results.md;
/// WCSPH and DFSPH alike): a discretisation error, which falls to −0.05 d and −0.007 d at
/// d = 5 mm ([`light_box_converges_to_its_archimedes_draft`]); the bound is that offset
/// and twice the twins' spread at ratio 0.1 (0.055 d, `light_box_twins_agree_across_solvers`),
/// the bound of WCSPH's and DFSPH's twins too. The 3% of the target is 0.037 d of the
/// 1.24 d draft at ratio 0.1, below that spread: at this resolution it is met at ratio 0.5
/// only, and at d = 5 mm at 0.1 in one run (its twins' mean −3.35%). Under weak coupling
/// the ratio 0.1 box blows up within 40 steps (the added-mass instability): asserted, so
/// that this test shows what the strong coupling changes. The drafts rise with the boxes'
/// weight as Archimedes says to 1% ([`rises_as_archimedes_says`]), a reading free of the
/// level's offset.
#[test]
fn light_boxes_rise_and_float() {
    let weak = release(0.1, "weak", "pcisph", 0.5);
    assert!(
        weak.error.is_some(),
        "the weak coupling no longer fails at ratio 0.1"
    );
    let drafts: Vec<(f64, f64)> = [0.05, 0.1, 0.2, 0.5]
        .iter()
        .map(|&ratio| floats(ratio, "pcisph", 0.2))
        .collect();
    // Measured 1.010 with a common offset of −0.139 d (docs/results.md).
    rises_as_archimedes_says(&drafts);
}

/// Archimedes without a level: the rise of the draft with the body's weight, from
/// `drafts` (Archimedes' draft with the water on top, the measured draft; in spacings) of
/// boxes of several densities in the same tank. The level the drafts are read from is
/// common to the runs, so the least-squares slope of the drafts against Archimedes' is free
/// of its offset; a buoyancy too strong or too weak by a fraction tilts it by that fraction.
/// Bound: the target's 3%, about the twins' spread (0.055-0.085 d,
/// `light_box_twins_agree_across_solvers`) over the 3.3-3.7 d the drafts span.
fn rises_as_archimedes_says(drafts: &[(f64, f64)]) {
    // The least-squares line `y = slope (x − x0)`, fitted as a falling one through the
    // negated drafts.
    let (x0, slope) = sph_study::zero_pressure_fit(drafts.iter().map(|(x, y)| (*x, -y)), 1.0)
        .expect("the drafts grow with the body's weight");
    println!(
        "drafts against Archimedes': slope {slope:.4}, common offset {:+.3} d",
        -slope * x0
    );
    assert!(
        (slope - 1.0).abs() < 0.03,
        "the drafts rise {slope:.4} times as fast as Archimedes' with the body's weight"
    );
}

/// The light box of ratio 0.1 (its 1.2 d draft at d = 1 cm the shallowest of the asserted
/// ones) at d = 1 cm and 5 mm: at the finer spacing its draft is within 3% of Archimedes'
/// (the target of strong coupling), and its offset in metres is less than half the coarser
/// one's, so that the offset converges at first order in the spacing at least. Measured
/// (docs/results.md): −1.04 mm (−8.4%) at 1 cm, −0.26 mm (−2.5%) at 5 mm; the 5 mm run's
/// f32 and shifted twins read −3.7% and −4.0% (`light_box_twins_at_half_the_spacing`), so
/// the 3% holds for this run, not beyond the twins' spread. Read with the
/// kernel volumes alone the level rose with the column's depth in spacings, and the
/// offsets were +0.15 mm and +0.86 mm (+8.2%): this test fails with that reading. The
/// finer run lasts twice as long (the heave's damping is the artificial viscosity's,
/// `ν = α h c/8`, halved with the spacing); about 2 minutes.
#[test]
fn light_box_converges_to_its_archimedes_draft() {
    let offset = |spacing: f64| {
        let slower = 0.01 / spacing;
        let scene = light_box_scene_at(0.1, "strong", "pcisph", spacing);
        let o = release_scene(&scene, slower * SETTLED_RUN.0, slower * SETTLED_RUN.1);
        assert!(o.error.is_none() && !o.nan, "d = {spacing}: {:?}", o.error);
        assert_eq!(o.capped_after_release, 0, "d = {spacing}: capped steps");
        (o.draft_error, o.draft_error * o.loaded_draft_in_d * spacing)
    };
    let ((_, coarse), (relative, fine)) = (offset(0.01), offset(0.005));
    assert!(
        relative.abs() < 0.03,
        "d = 5 mm: draft off by {:+.2}% of Archimedes'",
        100.0 * relative
    );
    assert!(
        fine.abs() < 0.5 * coarse.abs(),
        "the offset does not converge: {:+.3} mm at 1 cm, {:+.3} mm at 5 mm",
        1e3 * coarse,
        1e3 * fine
    );
}

/// WCSPH's twins of the light boxes. WCSPH couples explicitly (the bodies move between
/// its steps), but its steps are short (bounded by the sound speed: a mean Δt of 1.6e-4 s
/// over the first second of the ratio 0.5 release, against PCISPH's 3.2e-3 s), so the
/// body's response lags the fluid by a twentieth of a PCISPH step. The light box (ratio
/// 0.1, the added-mass case) with its draft within 0.2 d (about twice the twins' spread,
/// docs/results.md): measured from the filled level −0.105 d (−9.0%), as PCISPH's; ratio
/// 0.5, in the twins (`light_box_twins_agree_across_solvers`), −0.154 d. Seven seconds of WCSPH's
/// short steps are a minute of the suite, so the suite runs the one ratio.
#[test]
fn light_boxes_rise_and_float_under_wcsph() {
    floats(0.1, "wcsph", 0.2);
}

/// A box of density `ratio ρ0` under `solver` with strong coupling rises and floats: no
/// error, no NaN, no capped step after the rise, the draft from the filled level within
/// `bound` spacings of Archimedes'. Returns Archimedes' draft (with the water on top) and
/// the draft, in spacings.
fn floats(ratio: f64, solver: &str, bound: f64) -> (f64, f64) {
    let o = release_scene(
        &light_box_scene(ratio, "strong", solver),
        SETTLED_RUN.0,
        SETTLED_RUN.1,
    );
    assert!(o.error.is_none() && !o.nan, "ratio {ratio}: {:?}", o.error);
    assert_eq!(o.capped_after_release, 0, "ratio {ratio}: capped steps");
    // The offset in spacings, of Archimedes' draft with the water on top.
    let off_in_d = o.draft_error * o.loaded_draft_in_d;
    assert!(
        off_in_d.abs() < bound,
        "{solver} ratio {ratio}: draft off by {off_in_d:+.3} d ({:+.4} of Archimedes), \
         bound {bound} d",
        o.draft_error
    );
    (o.loaded_draft_in_d, o.loaded_draft_in_d + off_in_d)
}

/// The light boxes' draft offset at two resolutions (the same box at 16 x 8 and 32 x 16
/// spacings), with eq. (16)'s walls and with extrapolated wall pressures: an offset that
/// stays a fixed fraction of a spacing is the SPH free surface's resolution and halves
/// relative to the draft when the spacing halves; one that grows in spacings does not
/// converge at first order. A measurement for docs/results.md, not a bound: `cargo test
/// --test suite strong_coupling::light_box_draft_at_two_resolutions -- --ignored
/// --nocapture`.
#[test]
#[ignore = "a measurement of several minutes; its figures are in docs/results.md"]
fn light_box_draft_at_two_resolutions() {
    use splashdown::core::BoundaryPressure;
    for model in [BoundaryPressure::OneSided, BoundaryPressure::Extrapolated] {
        for ratio in [0.1, 0.5] {
            for spacing in [0.01, 0.005] {
                let mut scene = light_box_scene_at(ratio, "strong", "pcisph", spacing);
                scene.boundary_pressure = model;
                // The heave's damping is the artificial viscosity's, `ν = α h c/8`: at half
                // the spacing it takes twice as long to settle.
                let slower = 0.01 / spacing;
                let o = release_scene(&scene, slower * SETTLED_RUN.0, slower * SETTLED_RUN.1);
                assert!(o.error.is_none() && !o.nan, "d = {spacing}: {:?}", o.error);
                println!(
                    "{} ratio {ratio}, d = {spacing} m: Archimedes' draft {:.2} d, off by \
                     {:+.3} d ({:+.1}%) from the filled level, {:+.3} d ({:+.1}%) from the \
                     zero-pressure level, capped steps after 1 s {}, heave {:.3} d",
                    model.name(),
                    o.loaded_draft_in_d,
                    o.draft_error * o.loaded_draft_in_d,
                    100.0 * o.draft_error,
                    o.zero_pressure_error * o.loaded_draft_in_d,
                    100.0 * o.zero_pressure_error,
                    o.capped_after_release,
                    o.heave_in_d
                );
            }
        }
    }
}

/// The light boxes of ratios 0.05 and 0.2 and the light discs of ratios 0.1 and 0.5 at half
/// the spacing (d = 5 mm, 14 s, window 10-14 s; PCISPH with strong coupling, eq. 16): whether
/// the offsets from the filled level that the boxes show at d = 1 cm (0.10-0.16 d high) and
/// the discs too fall as the boxes of ratios 0.1 and 0.5 do
/// ([`light_box_converges_to_its_archimedes_draft`]). A measurement for docs/results.md:
/// `cargo test --test suite strong_coupling::light_bodies_at_half_the_spacing -- --ignored
/// --nocapture`.
#[test]
#[ignore = "four releases at d = 5 mm, about 9 minutes"]
fn light_bodies_at_half_the_spacing() {
    let spacing = 0.005;
    let slower = 0.01 / spacing;
    let scenes = [
        (
            "box",
            0.05,
            light_box_scene_at(0.05, "strong", "pcisph", spacing),
        ),
        (
            "box",
            0.2,
            light_box_scene_at(0.2, "strong", "pcisph", spacing),
        ),
        ("disc", 0.1, light_ball_scene_at(0.1, "pcisph", spacing)),
        ("disc", 0.5, light_ball_scene_at(0.5, "pcisph", spacing)),
    ];
    for (hull, ratio, scene) in scenes {
        let o = release_scene(&scene, slower * SETTLED_RUN.0, slower * SETTLED_RUN.1);
        assert!(o.error.is_none() && !o.nan, "{hull} {ratio}: {:?}", o.error);
        summarise(hull, ratio, &o, scene.spacing);
    }
}

/// Prints a finer-spacing release's offsets from Archimedes' draft, in spacings, per cent
/// and millimetres, from the filled, zero-pressure and far levels.
fn summarise(hull: &str, ratio: f64, o: &Outcome, spacing: f64) {
    let [filled, zero, far] = offsets(o);
    println!(
        "{hull} ratio {ratio}, d = {} mm: Archimedes' draft {:.2} d; off by {filled:+.3} d \
         ({:+.1}%, {:+.3} mm) from the filled level, {zero:+.3} d ({:+.1}%) from the \
         zero-pressure level, {far:+.3} d from the far level; capped steps after 1 s {}, \
         heave {:.3} d",
        1e3 * spacing,
        o.loaded_draft_in_d,
        100.0 * o.draft_error,
        1e3 * filled * spacing,
        100.0 * o.zero_pressure_error,
        o.capped_after_release,
        o.heave_in_d
    );
}

/// The light boxes' twins: each ratio under PCISPH (strong coupling) and WCSPH, each in f64,
/// in f32 and with the box started 0.2 d to the side (the carved lattice around it then
/// differs). Every run floats without error, NaN or capped step, and the two solvers'
/// mean offsets from the filled level agree within the larger of their twins' spreads, so
/// that the offset is shown to be neither solver's. Measured (docs/results.md): spreads
/// 0.055 d (PCISPH) and 0.058 d (WCSPH) at ratio 0.1, 0.085 and 0.060 d at 0.5; mean
/// offsets differ by 0.012 and 0.023 d. `cargo test --test suite
/// strong_coupling::light_box_twins -- --ignored --nocapture` (about 4 minutes on 2 cores).
#[test]
#[ignore = "twelve releases, about 4 minutes; the suite runs the f64 ones"]
fn light_box_twins_agree_across_solvers() {
    for ratio in [0.1, 0.5] {
        let make = |solver: &str| light_box_scene(ratio, "strong", solver);
        let [p, w] = ["pcisph", "wcsph"]
            .map(|solver| mean_and_spread(&twins(&make, solver, SETTLED_RUN.0, SETTLED_RUN.1), 0));
        assert!(
            (p.0 - w.0).abs() <= p.1.max(w.1),
            "ratio {ratio}: PCISPH {:+.3} d and WCSPH {:+.3} d differ beyond their twins' spread {:.3} d",
            p.0,
            w.0,
            p.1.max(w.1)
        );
    }
}

/// The light boxes' PCISPH twins at d = 5 mm (ratios 0.1 and 0.5; 14 s, window 10-14 s):
/// whether the 3% they meet there in single runs (`light_box_converges_to_its_archimedes_draft`)
/// holds beyond the twins' spread. Measured (docs/results.md): ratio 0.1 mean −3.35%,
/// spread 1.46% (not met); ratio 0.5 mean −0.60%, spread 0.88% (met). A measurement for docs/results.md: `cargo test --test
/// suite strong_coupling::light_box_twins_at_half_the_spacing -- --ignored --nocapture`.
#[test]
#[ignore = "six releases at d = 5 mm, about 10 minutes"]
fn light_box_twins_at_half_the_spacing() {
    let spacing = 0.005;
    let slower = 0.01 / spacing;
    for ratio in [0.1, 0.5] {
        let make = |solver: &str| light_box_scene_at(ratio, "strong", solver, spacing);
        let outcomes = twin_outcomes(
            &make,
            "pcisph",
            slower * SETTLED_RUN.0,
            slower * SETTLED_RUN.1,
        );
        let offsets: Vec<[f64; 3]> = outcomes.iter().map(offsets).collect();
        println!(
            "ratio {ratio}, d = 5 mm, PCISPH twins (Archimedes' drafts {:.2?} d):",
            outcomes
                .iter()
                .map(|o| o.loaded_draft_in_d)
                .collect::<Vec<_>>()
        );
        let (mean, spread) = mean_and_spread(&offsets, 0);
        let draft = outcomes[0].loaded_draft_in_d;
        println!(
            "  filled level: mean {:+.2}% of the draft, spread {:.2}%",
            100.0 * mean / draft,
            100.0 * spread / draft
        );
        mean_and_spread(&offsets, 1);
    }
}

/// The three twins of `make(solver)` (f64, f32, the body started 0.2 d to the side), each
/// run to `end` and averaged over its last `window` seconds.
fn twin_outcomes(
    make: &dyn Fn(&str) -> splashdown::Scene,
    solver: &str,
    end: f64,
    window: f64,
) -> Vec<Outcome> {
    use splashdown::scene::Precision;
    [
        (Precision::F64, 0.0),
        (Precision::F32, 0.0),
        (Precision::F64, 0.2),
    ]
    .into_iter()
    .map(|(precision, shift)| {
        let mut scene = make(solver);
        scene.precision = precision;
        scene.body[0].position[0] += shift * scene.spacing;
        release_scene(&scene, end, window)
    })
    .collect()
}

/// The offsets (in spacings) of an outcome's draft from Archimedes', read from the filled,
/// zero-pressure and far levels.
fn offsets(o: &Outcome) -> [f64; 3] {
    let d = o.loaded_draft_in_d;
    [
        o.draft_error * d,
        o.zero_pressure_error * d,
        o.top_error * d,
    ]
}

/// The offsets of the three twins ([`twin_outcomes`]); every twin floats without error,
/// NaN or capped step.
fn twins(
    make: &dyn Fn(&str) -> splashdown::Scene,
    solver: &str,
    end: f64,
    window: f64,
) -> Vec<[f64; 3]> {
    twin_outcomes(make, solver, end, window)
        .iter()
        .map(|o| {
            assert!(o.error.is_none() && !o.nan, "{solver}: {:?}", o.error);
            assert_eq!(o.capped_after_release, 0, "{solver}: capped steps");
            offsets(o)
        })
        .collect()
}

/// Mean and spread (max − min) of reading `k` of `twins`, printed.
fn mean_and_spread(twins: &[[f64; 3]], k: usize) -> (f64, f64) {
    let values: Vec<f64> = twins.iter().map(|t| t[k]).collect();
    let (lo, hi) = values
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
    let mean = values.iter().sum::<f64>() / values.len() as f64;
    let reading = ["filled", "zero-pressure", "far"][k];
    println!(
        "  {reading} level: offsets {values:+.3?} d, mean {mean:+.3} d, spread {:.3} d",
        hi - lo
    );
    (mean, hi - lo)
}

/// A disc of radius 0.12 m (12 spacings) and density `ratio ρ0`, its centre 0.15 m over
/// the floor of a 0.64 m x 0.32 m column (its top 5 spacings under the surface), released
/// at rest. At this size Archimedes' drafts are 2.3, 3.8, 6.1 and 12 spacings at ratios
/// 0.05, 0.1, 0.2 and 0.5 (the light boxes': 0.9-4.5 d with the water on their tops), so
/// 3% of the shallowest is 0.07 d. The column is 32 spacings deep: PCISPH at its defaults
/// (max norm, η = 1%, a cold start) iterates about as many times per step as the column
/// is deep (43 at rest here; 76 at 45 spacings, and a 65-spacing column runs into the cap
/// of 100: docs/known-gaps.md), which bounds the disc's size.
fn light_ball_scene(ratio: f64, solver: &str) -> splashdown::Scene {
    light_ball_scene_at(ratio, solver, 0.01)
}

/// The same at particle spacing `spacing` (m).
fn light_ball_scene_at(ratio: f64, solver: &str, spacing: f64) -> splashdown::Scene {
    let text = format!(
        "dimension = 2\nspacing = {spacing}\nsound_speed = 25.0\nviscosity = 0.05\nsolver = \"{solver}\"\n\
         gravity_ramp = 0.2\n\
         [[container]]\nmin = [0.0, 0.0]\nmax = [0.64, 0.6]\n[[fluid]]\nmin = [0.0, 0.0]\nmax = [0.64, 0.32]\n\
         [[body]]\nname = \"ball\"\nshape = \"ball\"\nradius = 0.12\nposition = [0.32, 0.15]\n\
         density = {}\ncarve = true\n",
        1000.0 * ratio
    );
    splashdown::Scene::from_toml_str(&text, "light ball").unwrap()
}

/// The run of the light bodies: 7 s, drafts averaged over the last 2. A disc
/// heaves with a period of about 0.6 s after it surfaces (0.4 s after the release) and the
/// heave decays slowly (kinetic energy 1.5 J/m at 1 s, 0.005 J/m at 5 s, ratio 0.1 under
/// PCISPH), so the window opens once it has settled; the boxes, which surface with water on
/// their tops, heave at 0.5-0.7 s too, and the 0.6 m tank's first sloshing mode has a
/// period of 0.9 s, so the window spans two of them at least.
const SETTLED_RUN: (f64, f64) = (7.0, 2.0);

/// Discs of density ratio 0.05-0.5 under PCISPH's strong coupling rise, surface and float:
/// no error, no NaN, no capped step after the rise, and Archimedes' draft within 3% (the
/// target of strong coupling, docs/results.md) read from the zero-pressure level, within
/// half a spacing from the filled and far levels (their reading's resolution, as for the
/// boxes). Measured from the zero-pressure level: −1.8%, +1.6%, +0.2%, +0.1% at ratios
/// 0.05, 0.1, 0.2, 0.5 (−0.04, +0.06, +0.01, +0.01 d); from the filled level −0.23, −0.16,
/// −0.18, −0.22 d (−9.7%, −4.3%, −3.0%, −1.8%); from the far level −0.32 to −0.41 d
/// (−17% to −2.9%). The twins' spreads (`light_ball_twins_agree_across_solvers`) are
/// 0.03-0.09 d, 3.7% of the shallowest draft: at ratio 0.05 the 3% is not resolved. Read
/// without a level, the drafts rise with the discs' weight at 0.998 times Archimedes' rate
/// (common offset −0.185 d; [`rises_as_archimedes_says`]).
#[test]
fn light_balls_rise_and_float() {
    let mut drafts = Vec::new();
    for ratio in [0.05, 0.1, 0.2, 0.5] {
        let o = release_scene(
            &light_ball_scene(ratio, "pcisph"),
            SETTLED_RUN.0,
            SETTLED_RUN.1,
        );
        assert!(o.error.is_none() && !o.nan, "ratio {ratio}: {:?}", o.error);
        assert_eq!(o.capped_after_release, 0, "ratio {ratio}: capped steps");
        assert!(
            o.zero_pressure_error.abs() < 0.03,
            "ratio {ratio}: draft off by {:+.4} of Archimedes from the zero-pressure level",
            o.zero_pressure_error
        );
        for (reading, e) in [("filled", o.draft_error), ("far", o.top_error)] {
            let off_in_d = e * o.loaded_draft_in_d;
            assert!(
                off_in_d.abs() < 0.5,
                "ratio {ratio}: draft off by {off_in_d:+.3} d from the {reading} level"
            );
        }
        let archimedes = o.loaded_draft_in_d;
        drafts.push((archimedes, archimedes * (1.0 + o.draft_error)));
    }
    rises_as_archimedes_says(&drafts);
}

/// The balls' twins (f64, f32, shifted 0.2 d) under PCISPH with strong coupling and under
/// WCSPH: the draft's offset from each reading with the twins' spread, and PCISPH and
/// WCSPH agreeing from the filled level within the larger spread (as the boxes': the level
/// is the fluid's volume, the same datum for both solvers; their zero-pressure levels read
/// their own pressure fields). A measurement for docs/results.md: `cargo test --test suite
/// strong_coupling::light_ball_twins -- --ignored --nocapture` (about 10 minutes on 2
/// cores, WCSPH's short steps most of it).
#[test]
#[ignore = "24 releases, about 10 minutes; the suite runs the PCISPH f64 ones"]
fn light_ball_twins_agree_across_solvers() {
    let mut disagree = Vec::new();
    for ratio in [0.05, 0.1, 0.2, 0.5] {
        let make = |solver: &str| light_ball_scene(ratio, solver);
        let mut filled = Vec::new();
        for solver in ["pcisph", "wcsph"] {
            let t = twins(&make, solver, SETTLED_RUN.0, SETTLED_RUN.1);
            println!("{solver} ratio {ratio}:");
            filled.push(mean_and_spread(&t, 0));
            mean_and_spread(&t, 1);
            mean_and_spread(&t, 2);
        }
        let (p, w) = (filled[0], filled[1]);
        if (p.0 - w.0).abs() > p.1.max(w.1) {
            disagree.push(format!(
                "ratio {ratio}: PCISPH {:+.3} d and WCSPH {:+.3} d differ beyond their twins' \
                 spread {:.3} d",
                p.0,
                w.0,
                p.1.max(w.1)
            ));
        }
    }
    assert!(disagree.is_empty(), "{disagree:?}");
}

/// Light boxes whose Archimedes draft is 4 spacings at every ratio (heights 80, 40, 20 and
/// 8 d at ratios 0.05, 0.1, 0.2, 0.5; widths 1.2 times the least that keeps them upright,
/// `b² > 6 s (1 − s) H²`), released with their bottoms 5 d over the floor and their tops
/// 5 d under the surface, under PCISPH with strong coupling and `max_dt = 1 ms` (the
/// 90-spacing column of the lightest does not hold still at the default steps:
/// docs/known-gaps.md, "Deep columns"). A box held still 4 d deep lacks 0.03 d of buoyancy
/// depth (docs/results.md), so at this draft 3% is 0.12 d, four times that. Each ratio's
/// three twins (f64, f32, the box started 0.2 d to the side), their offsets' mean and
/// spread from each reading of the level. A measurement for docs/results.md: `cargo test
/// --test suite strong_coupling::tall_light_boxes -- --ignored --nocapture` (about 5
/// minutes).
#[test]
#[ignore = "a measurement of about 5 minutes; its figures are in docs/results.md"]
fn tall_light_boxes_float_at_a_resolved_draft() {
    for ratio in [0.05f64, 0.1, 0.2, 0.5] {
        let height = 0.04 / ratio;
        let least = (6.0 * ratio * (1.0 - ratio)).sqrt() * height;
        let width = (1.2 * least / 0.02).ceil() * 0.02;
        let (tank, depth) = ((3.0 * width).max(0.6), height + 0.1);
        let text = format!(
            "dimension = 2\nspacing = 0.01\nsound_speed = 25.0\nviscosity = 0.05\n\
             solver = \"pcisph\"\ngravity_ramp = 0.2\n[time_step]\nmax_dt = 0.001\n\
             [[container]]\nmin = [0.0, 0.0]\nmax = [{tank}, {}]\n\
             [[fluid]]\nmin = [0.0, 0.0]\nmax = [{tank}, {depth}]\n\
             [[body]]\nname = \"box\"\nshape = \"cuboid\"\nhalf_extents = [{}, {}]\n\
             position = [{}, {}]\ndensity = {}\ncarve = true\n",
            depth + height,
            width / 2.0,
            height / 2.0,
            tank / 2.0,
            0.05 + height / 2.0,
            1000.0 * ratio
        );
        let scene = splashdown::Scene::from_toml_str(&text, "tall light box").unwrap();
        println!(
            "ratio {ratio}: box {width:.2} x {height:.2} m in a {tank:.2} x {depth:.2} m column"
        );
        let runs = twin_outcomes(
            &|_: &str| scene.clone(),
            "pcisph",
            SETTLED_RUN.0,
            SETTLED_RUN.1,
        );
        for o in &runs {
            assert!(o.error.is_none() && !o.nan, "ratio {ratio}: {:?}", o.error);
        }
        let t: Vec<[f64; 3]> = runs.iter().map(offsets).collect();
        for k in 0..3 {
            mean_and_spread(&t, k);
        }
    }
}

/// The same under DFSPH, whose bodies move inside both its solves: a light box (ratio 0.1)
/// and a moderate one (0.5) rise and float without error, NaN or capped steps, with
/// WCSPH's bound on the draft (0.2 d): measured −0.126 d (−12.1%) and −0.095 d (−2.2%) from
/// the filled level at the default warm start of a quarter, as high as PCISPH's.
#[test]
fn light_boxes_rise_and_float_under_dfsph() {
    let drafts: Vec<(f64, f64)> = [0.1, 0.5]
        .iter()
        .map(|&ratio| floats(ratio, "dfsph", 0.2))
        .collect();
    // Measured 1.009 (docs/results.md).
    rises_as_archimedes_says(&drafts);
}

/// Heavy boxes (`ratios` of the water's density, one per entry, stacked from the bottom up
/// as given) released at rest inside a 0.3 m column, 2 spacings apart and 0.12 m over the
/// floor, under `solver` (with strong coupling where it has a pressure solve), with the
/// scene's `[dfsph]` table `dfsph` (empty: DFSPH's defaults).
fn heavy_drop(ratios: &[f64], solver: &str, dfsph: &str) -> String {
    let mut text = format!(
        "dimension = 2\nspacing = 0.01\nsound_speed = 25.0\nviscosity = 0.05\nsolver = \"{solver}\"\n\
         gravity_ramp = 0.2\n{dfsph}[[container]]\nmin = [0.0, 0.0]\nmax = [0.6, 0.5]\n\
         [[fluid]]\nmin = [0.0, 0.0]\nmax = [0.6, 0.3]\n",
    );
    for (k, ratio) in ratios.iter().enumerate() {
        text += &format!(
            "[[body]]\nname = \"box {k}\"\nshape = \"cuboid\"\nhalf_extents = [0.06, 0.03]\n\
             position = [0.3, {}]\ndensity = {}\ncarve = true\n",
            0.15 + 0.08 * k as f64,
            1000.0 * ratio
        );
    }
    text
}

struct Settled {
    error: Option<String>,
    /// Largest fluid speed over the last 0.5 s, over the free-fall speed of the drop.
    speed_ratio: f64,
    penetrating: usize,
    escaped: usize,
    capped_after_settling: u64,
    /// Height of each box's centre over the floor at the end (m).
    heights: Vec<f64>,
}

fn settle(ratios: &[f64], end: f64, solver: &str, dfsph: &str) -> Settled {
    let text = heavy_drop(ratios, solver, dfsph);
    let scene = splashdown::Scene::from_toml_str(&text, "heavy boxes").unwrap();
    let mut sim = splashdown::SceneSimulation::new(&scene).unwrap();
    // The lowest box's bottom falls 0.12 m: v_ff = √(2 g h).
    let v_ff = (2.0 * 9.81 * 0.12f64).sqrt();
    let cap = iteration_cap(&scene);
    let mut out = Settled {
        error: None,
        speed_ratio: 0.0,
        penetrating: 0,
        escaped: 0,
        capped_after_settling: 0,
        heights: Vec::new(),
    };
    while sim.time() < end {
        if let Err(e) = sim.step() {
            out.error = Some(e.to_string());
            break;
        }
        let st = sim.stats();
        out.penetrating = out.penetrating.max(st.penetrating_particles);
        out.escaped = out.escaped.max(st.escaped_particles);
        if sim.time() > end - 0.5 {
            out.capped_after_settling += (st.iterations >= cap) as u64;
            let vmax = crate::common::fastest_speed_2d(&sim);
            out.speed_ratio = out.speed_ratio.max(vmax / v_ff);
        }
    }
    out.heights = sim.bodies().iter().map(|b| b.position[1]).collect();
    println!(
        "{solver} heavy {ratios:?}: t = {:.2}, error {:?}, max fluid speed over the last 0.5 s {:.3} v_ff, penetrating {}, escaped {}, capped in the last 0.5 s {}, box heights {:.4?}",
        sim.time(),
        out.error,
        out.speed_ratio,
        out.penetrating,
        out.escaped,
        out.capped_after_settling,
        out.heights
    );
    out
}

/// Heavy boxes (2, 5 and 10 times the water's density) fall through the water onto the
/// floor, and a 5x box onto a 2x box (a stack of two), under PCISPH with strong coupling:
/// they settle with the fluid nearly still (its fastest particle below 5% of the drop's
/// free-fall speed over the last 0.5 s), no fluid particle behind a wall or more than d/2
/// inside a body, no step at the iteration cap once settled, and each box resting on what
/// is below it (its centre within a spacing of its half height plus the rest gap 1.11 d
/// above the floor or the box below: the fluid film between the two layers, not a pinch).
#[test]
fn heavy_boxes_settle_on_the_floor_and_on_each_other() {
    // The stack settles later: its upper box lands on the lower one after 1 s.
    settle_all(
        &[
            (&[2.0][..], 2.5),
            (&[5.0], 2.5),
            (&[10.0], 2.5),
            (&[2.0, 5.0], 3.5),
        ],
        "pcisph",
        "",
    );
}

/// WCSPH's twins of a single heavy box and of the stack, with the same bounds (WCSPH
/// never iterates, so no step is capped). The single 5x box is read over 2.5-3 s: under
/// WCSPH the waves of its landing still reach 0.052 v_ff over 2-2.5 s, 0.026 v_ff after.
#[test]
fn heavy_boxes_settle_under_wcsph() {
    settle_all(&[(&[5.0][..], 3.0), (&[2.0, 5.0], 3.5)], "wcsph", "");
}

/// DFSPH's twins of the heavy boxes and the stack, with PCISPH's max norm ([`MAX_NORM`]),
/// and the same bounds. Its divergence-free solve moves the bodies too, so the contacts
/// rapier found hold their predicted velocities (`sph_core::rigid`). At DFSPH's defaults
/// the drops land and settle too, but the film under a box resting on the floor keeps
/// bursting ([`heavy_boxes_at_dfsph_defaults`]).
#[test]
fn heavy_boxes_settle_under_dfsph() {
    let cases: [(&[f64], f64); 4] = [
        (&[2.0][..], 2.5),
        (&[5.0], 2.5),
        (&[10.0], 2.5),
        (&[2.0, 5.0], 3.5),
    ];
    settle_all(&cases, "dfsph", MAX_NORM);
}

/// PCISPH's settings for DFSPH: the max norm at η = η_v = 1%.
const MAX_NORM: &str = "[dfsph]\nnorm = \"max\"\neta = 0.01\ndivergence_eta = 0.01\n";

/// A run of `scene` to `end`, read per 0.5 s: the fastest fluid particle (m/s) and the mean
/// iterations a step in each window, the most penetrating and escaped particles of any
/// step, and the last step.
struct Windows {
    fastest: Vec<f64>,
    iterations: Vec<f64>,
    worst: (usize, usize),
    last_dt: f64,
}

fn fastest_per_half_second(scene: &splashdown::Scene, end: f64) -> Windows {
    let mut sim = splashdown::SceneSimulation::new(scene).unwrap();
    let mut out = Windows {
        fastest: Vec::new(),
        iterations: Vec::new(),
        worst: (0, 0),
        last_dt: 0.0,
    };
    let (mut window, mut next, mut iterations, mut steps) = (0.0f64, 0.5, 0u64, 0u64);
    while sim.time() < end {
        sim.step().unwrap();
        let st = sim.stats();
        out.worst.0 = out.worst.0.max(st.penetrating_particles);
        out.worst.1 = out.worst.1.max(st.escaped_particles);
        (iterations, steps) = (iterations + st.iterations as u64, steps + 1);
        window = window.max(crate::common::fastest_speed_2d(&sim));
        if sim.time() >= next {
            out.fastest.push(window);
            out.iterations.push(iterations as f64 / steps as f64);
            (window, iterations, steps) = (0.0, 0, 0);
            next += 0.5;
        }
    }
    out.last_dt = sim.stats().dt;
    out
}

/// The drops of [`heavy_boxes_settle_under_dfsph`] at DFSPH's defaults (the mean norm at
/// η = η_v = 1%, warm start ¼), with the max norm (the 2x box) and with `peak_eta = 0.02`
/// beside the mean norm (all three drops): the fluid's fastest
/// particle over each 0.5 s to 6 s, of `v_ff`, and the mean iterations in each window.
/// Measured: every drop lands without a particle entering a body or leaving the tank (the
/// 5x box landing on the 2x one too); the 5x box and the stack settle (0.012 and 0.017
/// `v_ff` over the last window), but the fluid film under the single 2x box, one row
/// between its bottom and the floor, bursts sideways every second or two (0.136 `v_ff`
/// over 2-2.5 s, 0.067 over 4-4.5 s, 0.026 between), where under the max norm it decays
/// to 0.005-0.012 `v_ff` from 3.5 s at four times the iterations (23.7 a step against 5.9).
/// With the mean norm and a bound of 2% on the largest compression (`peak_eta`) the 2x
/// box's film bursts no more after 2.5 s (0.006-0.022 `v_ff`) at 11.8 iterations a step,
/// but the landings throw faster particles (the 5x box 5.1 `v_ff` in its first window
/// against 3.3, the stack 6.5 against 3.3) and the 2x box settles later (0.2 `v_ff` to 2.5 s).
/// Asserted: no error, penetration or escape, and every run below 0.05 `v_ff` over its
/// last window.
#[test]
#[ignore = "measurement: seven 6 s drops, about 30 seconds"]
fn heavy_boxes_at_dfsph_defaults() {
    let v_ff = (2.0 * 9.81 * 0.12f64).sqrt();
    let peak = "[dfsph]\npeak_eta = 0.02\n";
    let runs: [(&[f64], &str); 7] = [
        (&[2.0], ""),
        (&[2.0], MAX_NORM),
        (&[2.0], peak),
        (&[5.0], ""),
        (&[5.0], peak),
        (&[2.0, 5.0], ""),
        (&[2.0, 5.0], peak),
    ];
    for (ratios, dfsph) in runs {
        let text = heavy_drop(ratios, "dfsph", dfsph);
        let scene = splashdown::Scene::from_toml_str(&text, "heavy boxes").unwrap();
        let w = fastest_per_half_second(&scene, 6.0);
        let windows: Vec<String> = w
            .fastest
            .iter()
            .zip(&w.iterations)
            .map(|(v, it)| format!("{:.3} ({it:.1})", v / v_ff))
            .collect();
        let window = w.fastest.last().copied().unwrap_or(f64::NAN) / v_ff;
        let worst = w.worst;
        let norm = match dfsph {
            "" => "defaults",
            MAX_NORM => "max norm",
            _ => "peak_eta = 0.02",
        };
        println!("{ratios:?} at {norm}: fastest per 0.5 s, of v_ff (iterations): {windows:?}");
        assert_eq!(worst, (0, 0), "{ratios:?} {norm}: penetrating, escaped");
        assert!(window < 0.05, "{ratios:?} {norm}: {window} v_ff at the end");
    }
}

/// The drops `cases` (box ratios, end time) under `solver`, each asserted as
/// [`heavy_boxes_settle_on_the_floor_and_on_each_other`] says.
fn settle_all(cases: &[(&[f64], f64)], solver: &str, dfsph: &str) {
    let d = 0.01;
    let rest = 0.03 + 1.11 * d;
    for &(ratios, end) in cases {
        let s = settle(ratios, end, solver, dfsph);
        assert!(s.error.is_none(), "{ratios:?}: {:?}", s.error);
        assert!(
            s.speed_ratio < 0.05,
            "{ratios:?}: fluid speed {} v_ff",
            s.speed_ratio
        );
        assert_eq!((s.penetrating, s.escaped), (0, 0), "{ratios:?}");
        assert_eq!(s.capped_after_settling, 0, "{ratios:?}: capped steps");
        let mut below = 0.0;
        for h in &s.heights {
            let expected = below + rest;
            assert!(
                (h - expected).abs() < d,
                "{ratios:?}: a box at {h}, expected {expected}"
            );
            below = h + 0.03;
        }
    }
}

/// A copy of a coupled simulation (fluid, rapier world with its contacts, bodies) steps as
/// the original: the per-step benchmark of the two couplings starts both from one copied
/// state, which is only fair if nothing is lost in the copy. Not bit for bit: rayon's
/// reductions (the momentum, the solver's mean-norm stop test) sum in an order that
/// depends on work stealing, so two runs from one state differ by round-off (measured:
/// 1e-16 kg m/s in a momentum of 1e-6); 1e-9 m over 40 steps leaves round-off room and
/// catches lost state (the box, rising at about 0.1 m/s, moves 3e-4 m per step, so a
/// velocity dropped in the copy shows at once). The strong coupling's work inside the solve is counted
/// (`body_pair_evaluations`), the weak coupling's is zero.
#[test]
fn copied_simulation_steps_as_the_original() {
    let scene = light_box_scene(0.5, "strong", "pcisph");
    let mut sim = scene.build_coupled_2d::<f64>().unwrap();
    for _ in 0..60 {
        sim.step().unwrap();
    }
    let mut copy = sim.clone();
    for _ in 0..40 {
        let a = sim.step().unwrap().fluid.clone();
        let b = copy.step().unwrap().fluid.clone();
        assert_eq!(
            (a.iterations, a.dt),
            (b.iterations, b.dt),
            "the copy's step differs"
        );
        assert!((a.kinetic_energy - b.kinetic_energy).abs() <= 1e-9 * a.kinetic_energy);
        assert!(
            a.body_pair_evaluations > 0,
            "strong coupling counted no body pairs"
        );
    }
    let (x, y) = (
        &sim.fluid().fluid().positions,
        &copy.fluid().fluid().positions,
    );
    let apart = x
        .iter()
        .zip(y)
        .map(|(p, q)| (p - q).norm())
        .fold(0.0, f64::max);
    assert!(
        apart < 1e-9,
        "the copy's fluid moved differently: {apart:e} m"
    );
    let pose = |s: &sph_coupling::Coupled2<f64>| {
        use sph_coupling::RigidWorld;
        s.world().state(s.bodies()[0].handle).translation
    };
    let moved = (pose(&sim) - pose(&copy)).norm();
    assert!(
        moved < 1e-6,
        "the copy's body moved differently: {moved:e} m"
    );
    copy.set_mode(sph_coupling::CouplingMode::Weak);
    assert_eq!(copy.step().unwrap().fluid.body_pair_evaluations, 0);
}

/// The stack of [`heavy_boxes_settle_under_dfsph`] with and without the head bound
/// (`[time_step] head = 0.25`, docs/known-gaps.md, "Deep columns at rest"): the fluid's
/// fastest particle over each 0.5 s to 5 s. A solve stopped at `η` leaves velocities of
/// about `η h/Δt`, so the bound's shorter steps (1.5 ms against 3.2 ms) keep the settled
/// fluid moving. Measured: with the bound 0.045-0.056 `v_ff` from 3 to 5 s (`η h/Δt` =
/// 0.044 `v_ff`), without it decaying to 0.012 `v_ff` by 5 s. Asserted: without the bound
/// the last window is below half the bounded run's.
#[test]
#[ignore = "measurement: two 5 s runs of the stack, about 15 seconds"]
fn heavy_stack_under_the_head_bound() {
    let v_ff = (2.0 * 9.81 * 0.12f64).sqrt();
    let mut last = Vec::new();
    for head in [0.25, 0.0] {
        let text = heavy_drop(&[2.0, 5.0], "dfsph", MAX_NORM);
        let mut scene = splashdown::Scene::from_toml_str(&text, "heavy boxes").unwrap();
        scene.time_step.head = head;
        let w = fastest_per_half_second(&scene, 5.0);
        let windows: Vec<String> = w
            .fastest
            .iter()
            .map(|v| format!("{:.3}", v / v_ff))
            .collect();
        last.extend(w.fastest.iter().map(|v| v / v_ff));
        println!(
            "head {head}: fastest fluid particle per 0.5 s, of v_ff: {windows:?}; last dt {:.2e} s",
            w.last_dt
        );
    }
    let half = last.len() / 2;
    assert!(last[last.len() - 1] < 0.5 * last[half - 1], "{last:?}");
}

/// A ball of half the water's density floats with its centre on the waterline, by symmetry
/// and Archimedes alone (no section to integrate): a 3D check of the strong coupling under
/// PCISPH at its defaults. Radius 0.1 m = 5 d, centred on the surface of a 0.8 m x 0.8 m
/// pool 0.3 m deep (d = 2 cm, 19,000 fluid particles, the fluid under it carved out),
/// 3 s, averaged over the last second against the level the fluid's volume fills,
/// the bulk's kernel volumes `m/max(ρ, ρ0)` scaled to its counted number density, plus the
/// spherical cap below that level, over the base. Measured: the centre 0.107 d above it
/// (2.1% of the radius; +0.017 d with the kernel volumes alone). Bound: 3% of the
/// 5 d draft, 0.15 d, the floating-draft target. The other two readings of the surface
/// (`sph_study::free_surface`, as in 2D) are reported, not asserted: the zero-pressure level
/// puts the centre 0.098 d above it (over a mid-depth window instead, 0.28 d below: the
/// reading moves with its window), the top particles plus d/2 0.31 d above (docs/results.md).
#[test]
fn half_density_ball_floats_centred_on_the_waterline_3d() {
    let (d, radius, side) = (0.02, 0.1, 0.8);
    let text = format!(
        "dimension = 3\nspacing = {d}\nsound_speed = 20.0\nviscosity = 0.05\nsolver = \"pcisph\"\n\
         gravity_ramp = 0.2\n[[container]]\nmin = [0.0, 0.0, 0.0]\nmax = [{side}, {side}, 0.5]\n\
         [[fluid]]\nmin = [0.0, 0.0, 0.0]\nmax = [{side}, {side}, 0.3]\n\
         [[body]]\nname = \"ball\"\nshape = \"ball\"\nradius = {radius}\n\
         position = [0.4, 0.4, 0.3]\ndensity = 500.0\ncarve = true\n"
    );
    let scene = splashdown::Scene::from_toml_str(&text, "floating ball").unwrap();
    let mut sim = splashdown::SceneSimulation::new(&scene).unwrap();
    let (mut filled, mut zero, mut top, mut n) = (0.0, 0.0, 0.0, 0.0);
    let mut capped = 0;
    while sim.time() < 3.0 {
        sim.step().unwrap();
        if sim.time() < 1.0 {
            continue;
        }
        capped += sim.stats().capped as u32;
        if sim.time() < 2.0 || !sim.stats().step.is_multiple_of(10) {
            continue;
        }
        // The centre above each level is the radius less the draft read from it.
        let drafts = sph_study::drafts(&sim, &scene);
        filled += radius - drafts[0];
        zero += radius - drafts[1];
        top += radius - drafts[2];
        n += 1.0;
    }
    let (filled, zero, top) = (filled / n / d, zero / n / d, top / n / d);
    println!(
        "3D ball, ratio 0.5, R = 5 d: centre above the filled level {filled:+.3} d, above the \
         zero-pressure level {zero:+.3} d, above the top particles + d/2 {top:+.3} d; capped \
         steps after 1 s {capped}"
    );
    assert_eq!(capped, 0, "capped steps after the release");
    assert!(
        filled.abs() < 0.15,
        "centre {filled:+.3} d off the filled level"
    );
}

/// Where the light box's buoyancy comes from (ratio 0.5 and 0.1, d = 1 cm and 5 mm, PCISPH
/// with strong coupling, the settled window of [`SETTLED_RUN`], twice as long at 5 mm): the box's net fluid force
/// (upward on its bottom, less the water resting on its top), the fluid's pressure in
/// bands one spacing thick under the box's bottom (more than 2 d inside its width) and at
/// the same heights far from it (more than 8 d beyond it and 6 d from the walls), as heads
/// in spacings, `p/(ρ0 g d)`, with the bottom's depth below the filled level, and lines
/// through the far bands (the six next to the bottom, and the whole column). The upward
/// push on the bottom is the net force plus the water on the top; a box that floats where
/// the far fluid's pressure at its hull's depth carries that push is consistent with the
/// fluid's pressure field, and its draft error is then where that field puts its zero
/// against the filled level. A measurement for docs/results.md: `cargo test --test suite
/// strong_coupling::where_the_light_box_buoyancy_comes_from -- --ignored --nocapture`.
#[test]
#[ignore = "four releases, about 5 minutes"]
fn where_the_light_box_buoyancy_comes_from() {
    use splashdown::Field;
    for (ratio, spacing) in [(0.5, 0.01), (0.1, 0.01), (0.5, 0.005), (0.1, 0.005)] {
        let slower = 0.01 / spacing;
        let scene = light_box_scene_at(ratio, "strong", "pcisph", spacing);
        let mut sim = splashdown::SceneSimulation::new(&scene).unwrap();
        let (d, rho0, g) = (scene.spacing, scene.rest_density, 9.81);
        let (half_width, half_height) = (0.08, 0.04);
        while sim.time() < slower * (SETTLED_RUN.0 - SETTLED_RUN.1) {
            sim.step().unwrap();
        }
        let head = |p: f64| p / (rho0 * g * d);
        // Bands one spacing thick from the bottom down to two spacings over the floor.
        let (mut under, mut far) = ([(0.0, 0.0); 6], vec![(0.0, 0.0); 80]);
        let (mut net, mut water, mut depth, mut samples) = (0.0, 0.0, 0.0, 0.0);
        while sim.time() < slower * SETTLED_RUN.0 {
            for _ in 0..10 {
                sim.step().unwrap();
            }
            let body = &sim.bodies()[0];
            let (xc, bottom) = (body.position[0], body.position[1] - half_height);
            let surface = sph_study::free_surface(&sim, &scene).unwrap();
            let positions = sim.field(Field::Positions);
            for (x, p) in positions.chunks(2).zip(sim.field(Field::Pressures)) {
                let band = (bottom - x[1]) / d;
                if band < 0.0 || band >= far.len() as f64 || x[1] < 2.0 * d {
                    continue;
                }
                let off = (x[0] - xc).abs();
                let cell = if off < half_width - 2.0 * d && band < 6.0 {
                    &mut under[band as usize]
                } else if off > half_width + 8.0 * d && x[0] > 6.0 * d && x[0] < 0.6 - 6.0 * d {
                    &mut far[band as usize]
                } else {
                    continue;
                };
                cell.0 += head(p);
                cell.1 += 1.0;
            }
            let width = 2.0 * half_width;
            net += body.force[1] / (rho0 * g * width * d);
            water += sph_study::water_on_body(&sim, &scene, &surface) * g / (rho0 * g * width * d);
            depth += (surface.filled - bottom) / d;
            samples += 1.0;
        }
        let (net, water, depth) = (net / samples, water / samples, depth / samples);
        println!(
            "ratio {ratio}, d = {spacing} m: bottom {depth:.3} d below the filled level; net fluid force {net:.3} d \
             of head, the water on the top {water:.3} d, so the push on the bottom {:.3} d",
            net + water
        );
        for k in 0..6 {
            println!(
                "  {k}-{} d below the bottom ({:.2} d below the level): pressure head under the \
                 box {:.3} d, far from it {:.3} d",
                k + 1,
                depth + k as f64 + 0.5,
                under[k].0 / under[k].1,
                far[k].0 / far[k].1
            );
        }
        // Least-squares lines through the far bands' heads against their depths below the
        // filled level: the first six, and every band down to the floor's rows.
        let bands: Vec<(f64, f64)> = far
            .iter()
            .enumerate()
            .filter(|(_, c)| c.1 > 0.0)
            .map(|(k, c)| (depth + k as f64 + 0.5, c.0 / c.1))
            .collect();
        for (name, points) in [("six bands", &bands[..6]), ("every band", &bands[..])] {
            // Heads against heights (minus the depths): the line falls upwards.
            let (height, rise) =
                sph_study::zero_pressure_fit(points.iter().map(|(z, h)| (-z, *h)), 1.0)
                    .expect("the head grows with depth");
            println!(
                "  far line over {name} ({} of them): rises {rise:.4} d of head per spacing, \
                 meets zero {:+.3} d below the filled level, reads {:.3} d at the hull",
                points.len(),
                -height,
                rise * (depth + height)
            );
        }
    }
}

/// The light boxes of ratios 0.05 and 0.1 at a quarter of the spacing (d = 2.5 mm, a 240 x
/// 120 fluid block, 14 s, window 10-14 s as at d = 5 mm; PCISPH with strong coupling,
/// eq. 16): whether the offset from the filled level keeps falling in metres, and whether
/// the shallowest draft (ratio 0.05, 0.75 d at 1 cm) comes within 3% once it spans a few
/// spacings. Measured (docs/results.md): −2.7% and +1.0% (−0.155 and +0.10 mm). A measurement for docs/results.md: `cargo test --test suite
/// strong_coupling::light_boxes_at_a_quarter_of_the_spacing -- --ignored --nocapture`.
#[test]
#[ignore = "two releases at d = 2.5 mm, about 35 minutes"]
fn light_boxes_at_a_quarter_of_the_spacing() {
    let spacing = 0.0025;
    for ratio in [0.05, 0.1] {
        let scene = light_box_scene_at(ratio, "strong", "pcisph", spacing);
        let o = release_scene(&scene, 14.0, 4.0);
        assert!(o.error.is_none() && !o.nan, "ratio {ratio}: {:?}", o.error);
        summarise("box", ratio, &o, spacing);
    }
}
