use super::*;

fn swimming_world() -> World {
    let mut w = World::with_species(vec![Species::default_species()]).unwrap();
    let mut ids = Vec::new();
    for i in 0..24 {
        let a = i as f64 * 0.7;
        let f =
            w.add_fish(0, DVec3::new(i as f64 * 3.0, 0.0, 0.0), DVec3::new(a.cos(), a.sin(), 0.0)).unwrap();
        w.command(f, Command::Swim { speed: 0.2 + 0.8 * (i % 5) as f64 / 4.0 }).unwrap();
        ids.push(f);
    }
    w.command(ids[3], Command::Turn { degrees: 60.0 }).unwrap();
    w.command(ids[7], Command::Turn { degrees: -135.0 }).unwrap();
    w
}

fn run_on(threads: usize, steps: usize) -> World {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    let mut w = swimming_world();
    for _ in 0..steps {
        pool.install(|| w.step());
    }
    w
}

#[test]
fn world_step_is_identical_for_any_thread_count() {
    let one = run_on(1, 300);
    let two = run_on(2, 300);
    // Bit-identical, not merely close.
    assert_eq!(one.state().bodies, two.state().bodies);
    assert_eq!(one.state().motors, two.state().motors);
    // And the fishes did move.
    let moved = one.state().bodies[0].x[0].distance(swimming_world().state().bodies[0].x[0]);
    assert!(moved > 0.3, "fish 0 moved only {moved}");
}

#[test]
fn world_fish_swim_like_the_calibration_swimmer() {
    // The world's step and the calibration's single-fish step are the same physics.
    let mut w = World::with_species(vec![Species::default_species()]).unwrap();
    w.set_physics_only(true);
    let id = w.add_fish(0, DVec3::ZERO, DVec3::X).unwrap();
    w.command(id, Command::Swim { speed: 0.7 }).unwrap();
    let mut s = crate::motor::calibrate::Swimmer::new(Species::default_species());
    s.motor.speed = 0.7;
    for _ in 0..200 {
        w.step();
        s.step();
    }
    assert_eq!(w.state().bodies[0], s.body);
}

#[test]
fn a_removed_fishs_slot_is_reused_and_its_old_handle_refused() {
    let mut w = World::with_species(vec![Species::default_species()]).unwrap();
    let a = w.add_fish(0, DVec3::splat(5.0), DVec3::X).unwrap();
    let b = w.add_fish(0, DVec3::splat(8.0), DVec3::X).unwrap();
    w.remove_fish(a).unwrap();
    assert!(w.fish(a).is_none());
    assert_eq!(w.command(a, Command::Swim { speed: 1.0 }), Err(WorldError::NoSuchFish(a)));
    assert_eq!(w.ids().collect::<Vec<_>>(), vec![b]);
    let c = w.add_fish(0, DVec3::splat(3.0), DVec3::Y).unwrap();
    assert_eq!((c.index, c.generation), (a.index, 1));
    assert!(w.fish(a).is_none(), "the old handle must not resolve to the slot's new tenant");
    let p = w.fish(c).unwrap().position();
    assert!(p.distance(DVec3::splat(3.0)) < 0.5, "the new fish is where it was put: {p}");
    assert_eq!(w.state().live_count(), 2);
}

#[test]
fn muscles_drive_a_fish_directly_until_released() {
    let mut w = World::with_species(vec![Species::default_species()]).unwrap();
    w.set_physics_only(true);
    let id = w.add_fish(0, DVec3::splat(5.0), DVec3::X).unwrap();
    let mut squeeze = [0.0; crate::body::topology::MUSCLES];
    squeeze[0] = 0.8;
    w.command(id, Command::Muscles(squeeze)).unwrap();
    w.step();
    assert_eq!(w.fish(id).unwrap().body().contraction, squeeze);
    w.release(id).unwrap();
    w.step();
    // Back under the swim-MC at speed 0: no muscle contracts.
    assert!(w.fish(id).unwrap().body().contraction.iter().all(|&c| c == 0.0));
}

#[test]
fn a_snapshot_of_another_model_is_refused() {
    let mut w = World::with_species(vec![Species::default_species()]).unwrap();
    w.add_fish(0, DVec3::splat(5.0), DVec3::X).unwrap();
    let mut snap = w.snapshot();
    snap.fish[0].species = 3;
    assert!(matches!(w.restore(snap), Err(WorldError::Restore(_))));
    let mut snap = w.snapshot();
    snap.minds.clear();
    assert!(matches!(w.restore(snap), Err(WorldError::Restore(_))));
    assert_eq!(w.state().live_count(), 1, "a refused restore leaves the world as it was");
}

#[test]
fn species_of_another_time_step_and_unknown_species_are_typed_errors() {
    let mut slow = Species::default_species();
    slow.body.integrator.dt = 1.0 / 30.0;
    let err = World::with_species(vec![Species::default_species(), slow]).unwrap_err();
    assert!(matches!(err, WorldError::TimeStep { index: 1, .. }), "{err}");
    assert!(err.to_string().contains("share the world's time step"), "{err}");
    let mut w = World::with_species(vec![Species::default_species()]).unwrap();
    let err = w.add_fish(2, DVec3::ONE, DVec3::X).unwrap_err();
    assert_eq!(err, WorldError::NoSuchSpecies { index: 2, count: 1 });
    assert_eq!(w.state().fish.len(), 0, "nothing was added");
}
