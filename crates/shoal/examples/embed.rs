//! Shoal as a library: build a world in code, step it ten simulated seconds, print where
//! each fish is and what it intends. Run: `cargo run --release --example embed`.

use shoal::prelude::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // Two species from the built-in scene species: schooling prey and a predator.
    let prey = builtin_species("prey").ok_or("no built-in prey")?;
    let predator = builtin_species("predator").ok_or("no built-in predator")?;
    let tank = Tank::sized(DVec3::new(12.0, 12.0, 6.0));
    let mut world = World::with_tank(vec![prey, predator], tank, 7)?;
    for i in 0..8 {
        let at = DVec3::new(4.0 + 0.5 * (i % 4) as f64, 5.0 + 0.5 * (i / 4) as f64, 3.0);
        world.add_fish(0, at, DVec3::X)?;
    }
    world.add_fish(1, DVec3::new(9.0, 9.0, 3.0), -DVec3::X)?;
    while world.time() < 10.0 {
        world.step();
    }
    for f in world.fishes() {
        let (p, name) = (f.position(), &f.species().name);
        println!("{} ({name}): ({:.2}, {:.2}, {:.2}) m, {:?}", f.id(), p.x, p.y, p.z, f.intention());
    }
    Ok(())
}
