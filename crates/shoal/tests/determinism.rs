//! Determinism pinned (as Box2D's `test_determinism.c` pins it): a short scene's trajectory
//! hash ([`shoal::record::trajectory_hash`]) on one thread and on two equals a constant. The
//! constant changes only in a commit that says why (a change of the physics, the minds or
//! the scene format's defaults).

use shoal::record::TrajectoryHasher;
use shoal::scene;

/// The hash of `scenes/predator.toml` (a predator hunting six prey among rocks: senses,
/// minds, suction, swallowing and contacts all take part) over its first 600 steps.
/// (Changed on 2026-12-25: fishes perceive and think every third step by default; then the
/// same day, rounding only: the face forces divide once a face and take `expm1` from a
/// vector series, the integrator multiplies by reciprocals of its constants; then the
/// hunting predator steers while swimming instead of turning for small heading errors; then
/// the bodies' implicit stage in single precision by default, `PREDATOR_600_STEPS_DOUBLE`
/// the hash before it, which the double-precision stage still gives bit for bit.)
const PREDATOR_600_STEPS: &str = "57038173504f4fa5";

/// The same with the bodies' implicit stage in double precision (`world.precision =
/// "double"`): the trajectory of the releases before the single-precision stage.
const PREDATOR_600_STEPS_DOUBLE: &str = "23469c624e200697";

fn hash_on(threads: usize) -> String {
    hash_with(threads, true)
}

fn hash_with(threads: usize, single: bool) -> String {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/predator.toml");
    let scene = scene::load(path).expect("the shipped scene is valid");
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    let mut world = scene::build_world(&scene);
    world.model_mut().set_single_precision(single);
    let mut h = TrajectoryHasher::new();
    for step in 0..600 {
        pool.install(|| world.step());
        h.begin_step(step);
        for f in world.fishes() {
            h.add_fish(&f.nodes().map(|p| p.to_array()));
        }
    }
    h.hex()
}

#[test]
fn the_predator_scene_hashes_to_its_pinned_constant_on_one_and_two_threads() {
    let one = hash_on(1);
    let two = hash_on(2);
    assert_eq!(one, two, "the trajectory depends on the thread count");
    assert_eq!(one, PREDATOR_600_STEPS, "the trajectory changed: pin the new hash only with a reason");
}

#[test]
fn the_double_precision_stage_gives_the_trajectory_of_earlier_releases() {
    let one = hash_with(1, false);
    assert_eq!(hash_with(2, false), one, "the trajectory depends on the thread count");
    assert_eq!(one, PREDATOR_600_STEPS_DOUBLE, "the double-precision stage changed");
}
