//! Food (paper §1, §6.1; DESIGN §8): plankton particles that drift with the current and
//! slowly sink, that an open mouth's suction draws in, that are removed with an event when
//! eaten, and that respawn at a set rate.

use glam::DVec3;
use rand::Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::water::Region;

/// A handle to a food particle: its slot and the slot's generation, so that an eaten
/// particle's handle never resolves to the particle that later takes its slot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct FoodId {
    /// Slot in [`Food::particles`].
    pub index: u32,
    /// Generation of the slot: it grows each time the slot is reused.
    pub generation: u32,
}

/// One particle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Particle {
    /// Position, metres.
    pub pos: DVec3,
    /// Velocity, metres per second.
    pub vel: DVec3,
    /// Generation of its slot (see [`FoodId`]).
    pub generation: u32,
    /// False once eaten (the slot waits for a respawn).
    pub alive: bool,
    /// True for the bait on the hook (moved by the hook, never respawned).
    pub bait: bool,
    /// True for an egg (`crate::world::life`): it drifts and is eaten as food is, but is not
    /// counted against the food supply's `count` and is never respawned.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub egg: bool,
}

/// Food settings: how many plankton particles there are, how they come back, and how they
/// move. In a scene file, the `[food]` table (`count`, `respawn_per_minute`, `sink_speed`,
/// `region`); a scene without one has no food ([`FoodConfig::none`]). The particles' response
/// time and spawn layer are not in the file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default = "FoodConfig::none", deny_unknown_fields)]
#[non_exhaustive]
pub struct FoodConfig {
    /// Particles at the start; eaten ones are replaced up to this many.
    pub count: usize,
    /// New particles per simulated minute (until `count` are alive again).
    pub respawn_per_minute: f64,
    /// Settling speed relative to the water, metres per second (negative floats up).
    pub sink_speed: f64,
    /// Time for a particle's velocity to follow the water, seconds.
    #[serde(skip, default = "default_response_time")]
    pub response_time: f64,
    /// Particles spawn in the top `spawn_layer` fraction of the water column...
    #[serde(skip, default = "default_spawn_layer")]
    pub spawn_layer: f64,
    /// ...or, when set, anywhere in this box (metres).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub region: Option<Region>,
}

fn default_response_time() -> f64 {
    0.25
}

fn default_spawn_layer() -> f64 {
    0.5
}

impl Default for FoodConfig {
    /// 15 particles, 6 respawned a minute, sinking at 1 cm/s (a hand-built world's food).
    fn default() -> Self {
        Self {
            count: 15,
            respawn_per_minute: 6.0,
            sink_speed: 0.01,
            response_time: default_response_time(),
            spawn_layer: default_spawn_layer(),
            region: None,
        }
    }
}

impl FoodConfig {
    /// `count` particles with the default drift, sinking and respawn.
    pub fn count(count: usize) -> Self {
        FoodConfig { count, ..FoodConfig::default() }
    }

    /// `count` particles that neither sink nor respawn: a fixed meal where it is put.
    pub fn fixed(count: usize) -> Self {
        FoodConfig { count, respawn_per_minute: 0.0, sink_speed: 0.0, ..FoodConfig::default() }
    }

    /// No food and no respawning, particles sinking at 1 cm/s: what a scene without a
    /// `[food]` table has, and the default of each key a `[food]` table leaves out.
    pub fn none() -> Self {
        Self { count: 0, respawn_per_minute: 0.0, ..Self::default() }
    }
}

/// All food particles (the bait among them): the world's state. Their settings, a
/// [`FoodConfig`], are the world's model and are passed to what needs them.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Food {
    /// Every particle slot, live or eaten, the bait among them.
    pub particles: Vec<Particle>,
    /// Fractional particles owed by the respawn rate.
    pub respawn_debt: f64,
}

impl Food {
    /// Adds a particle at `pos`, reusing a dead slot; returns its handle.
    pub fn spawn(&mut self, pos: DVec3, bait: bool) -> FoodId {
        if let Some(i) = self.particles.iter().position(|p| !p.alive && !p.bait) {
            let p = &mut self.particles[i];
            p.generation += 1;
            *p = Particle { pos, vel: DVec3::ZERO, generation: p.generation, alive: true, bait, egg: false };
            return FoodId { index: i as u32, generation: p.generation };
        }
        self.particles.push(Particle { pos, vel: DVec3::ZERO, generation: 0, alive: true, bait, egg: false });
        FoodId { index: self.particles.len() as u32 - 1, generation: 0 }
    }

    /// Adds an egg at `pos` (see [`Particle::egg`]); returns its handle.
    pub fn spawn_egg(&mut self, pos: DVec3) -> FoodId {
        let id = self.spawn(pos, false);
        self.particles[id.index as usize].egg = true;
        id
    }

    /// The live particle of `id`.
    pub fn get(&self, id: FoodId) -> Option<&Particle> {
        self.particles.get(id.index as usize).filter(|p| p.alive && p.generation == id.generation)
    }

    /// Handle of slot `i`.
    pub fn id(&self, i: usize) -> FoodId {
        FoodId { index: i as u32, generation: self.particles[i].generation }
    }

    /// Number of live particles that are neither bait nor eggs.
    pub fn live(&self) -> usize {
        self.particles.iter().filter(|p| p.alive && !p.bait && !p.egg).count()
    }

    /// Removes a particle (eaten). Returns false if the handle was stale.
    pub fn remove(&mut self, id: FoodId) -> bool {
        match self.particles.get_mut(id.index as usize) {
            Some(p) if p.alive && p.generation == id.generation => {
                p.alive = false;
                true
            }
            _ => false,
        }
    }

    /// Drift: each particle's velocity relaxes towards the water's plus its settling velocity
    /// (exactly, over the step: `v ← u + (v − u)e^{−dt/τ}`), then it moves.
    pub fn drift(&mut self, config: &FoodConfig, dt: f64, water: impl Fn(DVec3) -> DVec3 + Sync) {
        let k = (-dt / config.response_time.max(1e-6)).exp();
        // Each particle on its own: in parallel, the same whatever the thread count.
        self.particles.par_iter_mut().filter(|p| p.alive && !p.bait).for_each(|p| {
            let target = water(p.pos) - DVec3::Z * config.sink_speed;
            p.vel = target + (p.vel - target) * k;
            p.pos += p.vel * dt;
        });
    }

    /// Suction of an open mouth (§6.1): of the particles `candidates` (slots), those within
    /// `radius` of `mouth` and in front of it (within 90° of `forward`) are drawn towards it at
    /// up to `speed` metres per second, faster the closer they are. The bait stays on its hook.
    pub fn suck(
        &mut self,
        candidates: &[u32],
        mouth: DVec3,
        forward: DVec3,
        radius: f64,
        speed: f64,
        dt: f64,
    ) {
        for &k in candidates {
            let Some(p) = self.particles.get_mut(k as usize) else { continue };
            if !p.alive || p.bait {
                continue;
            }
            let d = mouth - p.pos;
            let l = d.length();
            if l > radius || l <= 0.0 || (-d).dot(forward) < 0.0 {
                continue;
            }
            let pull = speed * (1.0 - l / radius);
            p.pos += d / l * (pull * dt).min(l);
        }
    }

    /// Respawns particles owed by the rate at random places in the spawn layer.
    pub fn respawn(&mut self, config: &FoodConfig, dt: f64, size: DVec3, rng: &mut impl Rng) -> usize {
        if self.live() >= config.count {
            self.respawn_debt = 0.0;
            return 0;
        }
        self.respawn_debt += config.respawn_per_minute / 60.0 * dt;
        let mut n = 0;
        while self.respawn_debt >= 1.0 && self.live() < config.count {
            self.respawn_debt -= 1.0;
            self.spawn_at_random(config, size, rng);
            n += 1;
        }
        n
    }

    /// Scatters `n` particles at random places where new food appears.
    pub fn scatter(&mut self, config: &FoodConfig, n: usize, size: DVec3, rng: &mut impl Rng) {
        for _ in 0..n {
            self.spawn_at_random(config, size, rng);
        }
    }

    /// One particle at a random place in the spawn region (or the spawn layer of a tank of
    /// `size`).
    fn spawn_at_random(&mut self, config: &FoodConfig, size: DVec3, rng: &mut impl Rng) {
        let (lo, hi) = config.region.map(|r| r.corners()).unwrap_or_else(|| {
            let z0 = size.z * (1.0 - config.spawn_layer.clamp(0.0, 1.0));
            (
                DVec3::new(0.05 * size.x, 0.05 * size.y, z0),
                DVec3::new(0.95 * size.x, 0.95 * size.y, 0.98 * size.z),
            )
        });
        let u = DVec3::new(rng.random::<f64>(), rng.random::<f64>(), rng.random::<f64>());
        self.spawn(lo + (hi - lo) * u, false);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_food_table_reads_into_the_config() {
        let c: FoodConfig =
            toml::from_str("count = 30\nregion = { min = [1, 1, 1], max = [2, 2, 2] }\n").unwrap();
        assert_eq!(
            c,
            FoodConfig {
                count: 30,
                region: Some(Region { min: [1.0; 3], max: [2.0; 3] }),
                ..FoodConfig::none()
            }
        );
        assert_eq!(
            (c.respawn_per_minute, c.sink_speed, c.response_time, c.spawn_layer),
            (0.0, 0.01, 0.25, 0.5)
        );
        let file = toml::to_string(&c).unwrap();
        assert!(!file.contains("response_time") && !file.contains("spawn_layer"), "{file}");
        assert!(toml::from_str::<FoodConfig>("response_time = 1.0\n").is_err());
    }
}
