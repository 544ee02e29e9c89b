use std::mem::size_of;
fn main() {
    println!("Lineage {}", size_of::<shoal::genome::Lineage>());
    println!("Control {}", size_of::<shoal::fish::Control>());
    println!("Courtship {}", size_of::<shoal::mind::courtship::Courtship>());
    println!("CourtshipBox {}", size_of::<shoal::mind::courtship::CourtshipBox>());
    println!("MindState {}", size_of::<shoal::mind::MindState>());
    println!("Percept {}", size_of::<shoal::senses::Percept>());
    println!("Look {}", size_of::<shoal::senses::perceive::Look>());
    println!("Focus {}", size_of::<shoal::mind::focus::Focus>());
    println!("Memory {}", size_of::<Option<shoal::mind::Memory>>());
    println!("Habits {}", size_of::<shoal::mind::FishHabits>());
    println!("Particle {}", size_of::<shoal::world::food::Particle>());
    println!("EnergyLedger {}", size_of::<shoal::body::EnergyLedger>());
    println!("ObstaclePercept {}", size_of::<shoal::senses::ObstaclePercept>());
}
