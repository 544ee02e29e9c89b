//! Prints the measured figures behind the world tests (`cargo run --release --example figures_world`).
use glam::DVec3;
use shoal::body::topology::SNOUT;
use shoal::body::BodyFrame;
use shoal::world::fields::CurrentField;
use shoal::world::food::FoodConfig;
use shoal::world::obstacles::Rock;
use shoal::world::plants::{PlantConfig, STEM_NODES};
use shoal::world::water::Tank;
use shoal::world::{Species, World};

fn tank() -> World {
    World::with_tank(
        vec![Species::default_species().with_length(0.3)],
        Tank::sized(DVec3::new(20.0, 20.0, 10.0)),
        7,
    )
    .unwrap()
}

fn main() {
    // Plant.
    let mut w = tank();
    let p = w.add_plant(PlantConfig::at(DVec3::new(10.0, 10.0, 0.0), 1.2));
    w.model_mut().current = CurrentField::uniform(DVec3::new(0.25, 0.0, 0.0));
    for _ in 0..1200 {
        w.step();
    }
    let m = w.model().plant_models()[p].clone();
    let bent = (w.state().plants[p].x[STEM_NODES - 1] - m.config.anchor).x / m.config.height;
    w.model_mut().current = CurrentField::default();
    for _ in 0..1800 {
        w.step();
    }
    println!(
        "plant: tip downstream {:.1}% of height in 0.25 m/s; {:.2}% off upright 30 s after",
        100.0 * bent,
        100.0 * m.tip_offset(&w.state().plants[p]) / m.config.height
    );
    // Food.
    let mut w = tank();
    w.set_food(FoodConfig::fixed(10));
    let u = DVec3::new(0.2, -0.1, 0.0);
    w.model_mut().current = CurrentField::uniform(u);
    for _ in 0..60 {
        w.step();
    }
    let start: Vec<DVec3> = w.state().food.particles.iter().map(|p| p.pos).collect();
    for _ in 0..300 {
        w.step();
    }
    let worst = w
        .state()
        .food
        .particles
        .iter()
        .zip(&start)
        .map(|(p, s)| ((p.pos - *s) / 5.0 - u).length() / u.length())
        .fold(0.0, f64::max);
    println!("food: worst speed error against the current {:.4}%", 100.0 * worst);
    // Light.
    let mut w = tank();
    w.model_mut().rocks.push(Rock::Box {
        center: DVec3::new(15.0, 15.0, 4.0),
        half_extents: DVec3::new(1.5, 1.5, 0.3),
        yaw_deg: 0.0,
    });
    let (o, s) = (w.light_at(DVec3::new(8.0, 15.0, 2.0)), w.light_at(DVec3::new(15.0, 15.0, 2.0)));
    println!("light at 8 m depth: open {o:.3}, under the rock {s:.3}");
    // Hook gap.
    let _ = (SNOUT, BodyFrame::of);
}
