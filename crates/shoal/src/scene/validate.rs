//! Scene validation: ranges, resource limits, names and positions, checked on the typed
//! scene after it has been read. Each rule yields a [`Problem`] naming the field's dotted
//! path; the caller places it in the file.
//!
//! Resource limits come first and need no allocation: a population of 10⁹ fishes is refused
//! by adding up counts, before anything is made for a single fish.

use super::error::{nearest, ErrorKind, Problem};
use super::limits::*;
use super::model::{HookAction, Kind, Region, Rock, Scene, WorldDef};
use super::species::BUILTIN_NAMES;
use super::tagged::Tagged;

/// The problems of `scene`, in the order the rules ran. `tagged` holds what the file's rock
/// and hook step tables got wrong before they were read (nothing, for a scene built in code):
/// its problems are reported with their rock or step, and nothing is reported about the
/// stand-in values it patched in.
pub(crate) fn check(scene: &Scene, tagged: Tagged) -> Vec<Problem> {
    let mut c = Checker { out: Vec::new(), tagged };
    c.limits(scene);
    c.top(scene);
    c.world(&scene.world);
    c.species(scene);
    c.populations(scene);
    c.rocks(scene);
    c.plants(scene);
    c.food(scene);
    c.hook(scene);
    c.life(scene);
    c.camera(scene);
    c.out
}

/// An interval bound: value and whether it is included.
#[derive(Clone, Copy)]
enum B {
    In(f64),
    Ex(f64),
}

fn interval(lo: B, hi: B) -> String {
    let (l, lb) = match lo {
        B::In(v) => (v, '['),
        B::Ex(v) => (v, '('),
    };
    let (h, hb) = match hi {
        B::In(v) => (v, ']'),
        B::Ex(v) => (v, ')'),
    };
    format!("a number in {lb}{}, {}{hb}", num(l), num(h))
}

/// An integer with thousands separators, e.g. 100,000.
pub(crate) fn thousands(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// A number as a person would write it (no "1e-4" surprises for common values).
fn num(v: f64) -> String {
    if v == v.trunc() && v.abs() < 1e15 {
        format!("{}", v as i64)
    } else {
        format!("{v}")
    }
}

struct Checker {
    out: Vec<Problem>,
    tagged: Tagged,
}

impl Checker {
    fn push(&mut self, p: Problem) {
        if !self.tagged.is_patched(&p.field) {
            self.out.push(p);
        }
    }

    /// Checks `lo ⋚ v ⋚ hi`; NaN and ∞ (possible in scenes built in code) are `not_finite`.
    fn range(&mut self, field: impl Into<String>, v: f64, lo: B, hi: B) -> bool {
        let field = field.into();
        if !v.is_finite() {
            self.push(Problem::new(ErrorKind::NotFinite, field, "a finite number").found(format!("{v}")));
            return false;
        }
        let ok_lo = match lo {
            B::In(l) => v >= l,
            B::Ex(l) => v > l,
        };
        let ok_hi = match hi {
            B::In(h) => v <= h,
            B::Ex(h) => v < h,
        };
        if !(ok_lo && ok_hi) {
            self.push(
                Problem::new(ErrorKind::OutOfRange, field, interval(lo, hi))
                    .found(format!("the number {}", num(v))),
            );
            return false;
        }
        true
    }

    fn int_range(&mut self, field: String, v: u32, lo: u32, hi: u32) {
        if v < lo || v > hi {
            self.push(
                Problem::new(ErrorKind::OutOfRange, field, format!("an integer in [{lo}, {hi}]"))
                    .found(format!("the integer {v}")),
            );
        }
    }

    fn vec3(&mut self, field: &str, v: [f64; 3], lo: B, hi: B) -> bool {
        let mut ok = true;
        for (i, x) in v.into_iter().enumerate() {
            ok &= self.range(format!("{field}[{i}]"), x, lo, hi);
        }
        ok
    }

    /// A count against its limit; `what` names the things counted.
    fn limit(&mut self, field: impl Into<String>, n: u64, max: u64, what: &str) -> bool {
        if n > max {
            self.push(
                Problem::new(ErrorKind::ResourceLimit, field, format!("at most {} {what}", thousands(max)))
                    .found(format!("{} {what}", thousands(n))),
            );
            return false;
        }
        true
    }

    /// One coordinate inside the world: finite and in [0, max].
    fn coord(&mut self, field: String, v: f64, max: f64) -> bool {
        if !v.is_finite() {
            self.push(Problem::new(ErrorKind::NotFinite, field, "a finite number").found(format!("{v}")));
            false
        } else if v < 0.0 || v > max {
            self.push(
                Problem::new(
                    ErrorKind::OutsideWorld,
                    field,
                    format!("a coordinate inside the world, in [0, {}]", num(max)),
                )
                .found(format!("the number {}", num(v))),
            );
            false
        } else {
            true
        }
    }

    /// A point inside the world box (each coordinate finite, 0 ≤ pᵢ ≤ sizeᵢ).
    fn inside(&mut self, field: &str, p: [f64; 3], world: &WorldDef) -> bool {
        let mut ok = true;
        for i in 0..3 {
            ok &= self.coord(format!("{field}[{i}]"), p[i], world.size[i]);
        }
        ok
    }

    /// A region: inside the world, min < max, and not wholly under the seabed.
    fn region(&mut self, field: &str, r: &Region, world: &WorldDef) {
        let a = self.inside(&format!("{field}.min"), r.min, world);
        let b = self.inside(&format!("{field}.max"), r.max, world);
        if !(a && b) {
            return;
        }
        for i in 0..3 {
            if r.min[i] >= r.max[i] {
                self.push(
                    Problem::new(
                        ErrorKind::Inconsistent,
                        format!("{field}.max[{i}]"),
                        format!("a number greater than min[{i}] = {}", num(r.min[i])),
                    )
                    .found(format!("the number {}", num(r.max[i]))),
                );
                return;
            }
        }
        let floor = world.seabed.min_height();
        if r.max[2] <= floor {
            self.push(
                Problem::new(
                    ErrorKind::OutsideWorld,
                    format!("{field}.max[2]"),
                    format!("a region reaching above the seabed's lowest point, z = {}", num(floor)),
                )
                .found(format!("the number {}", num(r.max[2]))),
            );
        }
    }

    fn limits(&mut self, s: &Scene) {
        self.limit("species", s.species.len() as u64, MAX_SPECIES, "species");
        self.limit("population", s.population.len() as u64, MAX_POPULATIONS, "populations");
        let mut total: u64 = 0;
        for (i, p) in s.population.iter().enumerate() {
            total = total.saturating_add(p.count);
            if total > MAX_FISHES {
                self.push(
                    Problem::new(
                        ErrorKind::ResourceLimit,
                        format!("population[{i}].count"),
                        format!("at most {} fishes in the whole scene", thousands(MAX_FISHES)),
                    )
                    .found(format!("{} fishes up to this population", thousands(total))),
                );
                break;
            }
        }
        self.limit("rock", s.rock.len() as u64, MAX_ROCKS, "rocks");
        self.limit("plant", s.plant.len() as u64, MAX_PLANTS, "plants");
        let mut nodes: u64 = 0;
        for (i, p) in s.plant.iter().enumerate() {
            nodes = nodes.saturating_add(u64::from(p.segments).saturating_mul(1 + u64::from(p.fronds)));
            if nodes > MAX_PLANT_NODES {
                self.push(
                    Problem::new(
                        ErrorKind::ResourceLimit,
                        format!("plant[{i}]"),
                        format!(
                            "at most {} plant segments, counted as segments × (1 + fronds), in all",
                            thousands(MAX_PLANT_NODES)
                        ),
                    )
                    .found(format!("{} up to this plant", thousands(nodes))),
                );
                break;
            }
        }
        self.limit("food.count", s.food.count as u64, MAX_FOOD, "food particles");
        self.limit("world.current.vortex", s.world.current.vortices.len() as u64, MAX_VORTICES, "vortices");
        self.limit("world.temperature.vent", s.world.temperature.vents.len() as u64, MAX_VENTS, "vents");
        if let Some(h) = &s.hook {
            self.limit("hook.script", h.script.len() as u64, MAX_HOOK_STEPS, "hook steps");
        }
        self.limit("camera.script", s.camera.script.len() as u64, MAX_CAMERA_KEYS, "camera keyframes");
    }

    fn top(&mut self, s: &Scene) {
        self.range("dt", s.dt, B::In(MIN_DT), B::In(MAX_DT));
        if s.seed > i64::MAX as u64 {
            self.push(
                Problem::new(ErrorKind::OutOfRange, "seed", format!("an integer in [0, {}]", i64::MAX))
                    .found(format!("{}", s.seed)),
            );
        }
    }

    fn world(&mut self, w: &WorldDef) {
        let size_ok = self.vec3("world.size", w.size, B::In(0.1), B::In(10_000.0));
        self.range("world.visibility", w.visibility, B::Ex(0.0), B::In(10_000.0));
        self.range("world.viscosity", w.viscosity, B::In(0.01), B::In(100.0));
        self.range("world.think_every", f64::from(w.think_every), B::In(1.0), B::In(60.0));
        self.range("world.attend", f64::from(w.attend), B::In(1.0), B::In(100_000.0));
        let hs = &w.seabed.heights;
        if !hs.is_empty() {
            let cols = hs[0].len();
            let side = MAX_SEABED_SIDE as u64;
            if self.limit("world.seabed.heights", hs.len() as u64, side, "rows of heights")
                && self.limit("world.seabed.heights[0]", cols as u64, side, "heights in a row")
            {
                if hs.len() < 2 || cols < 2 {
                    self.push(
                        Problem::new(
                            ErrorKind::InvalidValue,
                            "world.seabed.heights",
                            "a grid of at least 2 × 2 heights",
                        )
                        .found(format!("{} × {}", hs.len(), cols)),
                    );
                }
                let top = 0.9 * w.size[2];
                for (j, row) in hs.iter().enumerate() {
                    if row.len() != cols {
                        self.push(
                            Problem::new(
                                ErrorKind::Inconsistent,
                                format!("world.seabed.heights[{j}]"),
                                format!("a row of {cols} heights, like row 0"),
                            )
                            .found(format!("{} heights", row.len())),
                        );
                    }
                    for (i, &h) in row.iter().enumerate() {
                        if size_ok {
                            self.range(format!("world.seabed.heights[{j}][{i}]"), h, B::In(0.0), B::In(top));
                        }
                    }
                }
            }
        }
        let c = &w.current;
        let speed = c.uniform.length();
        if self.vec3("world.current.uniform", c.uniform.to_array(), B::In(-MAX_CURRENT), B::In(MAX_CURRENT))
            && speed > MAX_CURRENT
        {
            self.push(
                Problem::new(
                    ErrorKind::OutOfRange,
                    "world.current.uniform",
                    format!("a velocity of at most {} m/s", num(MAX_CURRENT)),
                )
                .found(format!("{speed:.3} m/s")),
            );
        }
        for (k, v) in c.vortices.iter().enumerate() {
            let f = format!("world.current.vortex[{k}]");
            if size_ok {
                self.inside(&format!("{f}.center"), v.center.to_array(), w);
            }
            if self.vec3(&format!("{f}.axis"), v.axis.to_array(), B::In(-1e6), B::In(1e6))
                && v.axis.length() < 1e-9
            {
                self.push(
                    Problem::new(ErrorKind::InvalidValue, format!("{f}.axis"), "a nonzero direction")
                        .found("[0, 0, 0]"),
                );
            }
            self.range(format!("{f}.strength"), v.strength, B::In(-MAX_CURRENT), B::In(MAX_CURRENT));
            self.range(format!("{f}.core_radius"), v.core_radius, B::Ex(0.0), B::In(10_000.0));
            self.range(format!("{f}.period"), v.period, B::In(0.0), B::In(1e6));
        }
        let t = &w.temperature;
        self.range("world.temperature.surface", t.surface, B::In(-5.0), B::In(50.0));
        self.range("world.temperature.bottom", t.bottom, B::In(-5.0), B::In(50.0));
        for (k, v) in t.vents.iter().enumerate() {
            let f = format!("world.temperature.vent[{k}]");
            if size_ok {
                self.inside(&format!("{f}.position"), v.position.to_array(), w);
            }
            self.range(format!("{f}.radius"), v.radius, B::Ex(0.0), B::In(10_000.0));
            self.range(format!("{f}.extra"), v.extra, B::In(-50.0), B::In(100.0));
        }
        self.range("world.light.surface", w.light.surface, B::In(0.0), B::In(10.0));
        self.range("world.light.attenuation", w.light.attenuation, B::In(0.0), B::In(10.0));
        self.range("world.light.shade", w.light.shade, B::In(0.0), B::In(1.0));
    }

    fn species(&mut self, s: &Scene) {
        for (i, sp) in s.species.iter().enumerate() {
            let f = |k: &str| format!("species[{i}].{k}");
            let chars = sp.name.chars().count();
            if chars == 0 || chars > 64 || sp.name.trim() != sp.name {
                self.push(
                    Problem::new(
                        ErrorKind::InvalidValue,
                        f("name"),
                        "a name of 1 to 64 characters without surrounding spaces",
                    )
                    .found(format!("{:?}", sp.name)),
                );
            }
            if let Some(j) = s.species[..i].iter().position(|o| o.name == sp.name) {
                self.push(
                    Problem::new(
                        ErrorKind::DuplicateName,
                        f("name"),
                        format!("a name not used before (species[{j}] has it)"),
                    )
                    .found(format!("{:?}", sp.name)),
                );
            }
            self.range(f("body_length"), sp.body_length, B::In(0.02), B::In(5.0));
            let m = &sp.mind;
            self.range(f("mind.p0"), m.p0, B::Ex(0.0), B::In(0.1));
            self.range(f("mind.p1"), m.p1, B::Ex(0.0), B::In(0.1));
            self.range(f("mind.d0"), m.d0, B::Ex(0.0), B::In(10_000.0));
            self.range(f("mind.alpha"), m.alpha, B::Ex(0.0), B::In(1000.0));
            let f0 = self.range(f("mind.f0"), m.f0, B::In(0.1), B::In(0.5));
            let f1 = self.range(f("mind.f1"), m.f1, B::Ex(0.0), B::In(1.0));
            if f0 && f1 && m.f1 <= m.f0 {
                self.push(
                    Problem::new(
                        ErrorKind::Inconsistent,
                        f("mind.f1"),
                        format!("a number greater than f0 = {} (f0 < f1, §5)", num(m.f0)),
                    )
                    .found(format!("the number {}", num(m.f1))),
                );
            }
            self.range(f("mind.r"), m.r, B::Ex(0.0), B::Ex(0.5));
            self.range(f("mind.persistence"), m.persistence, B::In(0.0), B::In(100.0));
            self.vec3(&f("sensitivity_box"), sp.sensitivity_box, B::Ex(0.0), B::In(20.0));
            self.range(f("mouth.gape"), sp.mouth.gape, B::Ex(0.0), B::In(0.5));
            self.range(f("mouth.suction"), sp.mouth.suction, B::In(0.0), B::In(10.0));
            if sp.habits.schools && sp.kind != Kind::Prey {
                self.push(
                    Problem::new(
                        ErrorKind::Inconsistent,
                        f("habits.schools"),
                        "false: only prey school (predators hunt alone, pacifists court instead, §6)",
                    )
                    .found(format!("true for a {:?} species", sp.kind).to_lowercase()),
                );
            }
        }
    }

    fn populations(&mut self, s: &Scene) {
        let w = &s.world;
        for (i, p) in s.population.iter().enumerate() {
            let f = |k: &str| format!("population[{i}].{k}");
            let def = s.population_species(p);
            if def.is_none() {
                let known = s.species.iter().map(|d| d.name.as_str()).chain(BUILTIN_NAMES);
                self.push(
                    Problem::new(
                        ErrorKind::UnknownSpecies,
                        f("species"),
                        "a species of the scene or a built-in one (default, prey, predator)",
                    )
                    .found(format!("{:?}", p.species))
                    .suggest(nearest(&p.species, known)),
                );
            }
            self.range(f("sex_ratio"), p.sex_ratio, B::In(0.0), B::In(1.0));
            let size_ok = self.range(f("size"), p.size, B::In(0.25), B::In(4.0));
            if let Some(r) = &p.region {
                self.region(&f("region"), r, w);
            }
            if let (Some(d), true) = (def, size_ok) {
                let len = d.body_length * p.size;
                let room = w.size.iter().copied().fold(f64::INFINITY, f64::min);
                if len.is_finite() && len >= room {
                    self.push(
                        Problem::new(
                            ErrorKind::Inconsistent,
                            f("size"),
                            format!("fishes shorter than the world's smallest side, {} m", num(room)),
                        )
                        .found(format!("fishes {len:.3} m long")),
                    );
                }
            }
        }
    }

    /// Rock positions and sizes. (Which keys a rock's shape has is checked on the file's
    /// tables, before they are read: a [`Rock`] has exactly its shape's fields.)
    fn rocks(&mut self, s: &Scene) {
        let w = &s.world;
        for (i, r) in s.rock.iter().enumerate() {
            let f = |k: &str| format!("rock[{i}].{k}");
            let keys = self.tagged.rock(i);
            self.out.extend(keys);
            match *r {
                Rock::Sphere { center, radius } => {
                    self.inside(&f("center"), center.to_array(), w);
                    self.range(f("radius"), radius, B::Ex(0.0), B::In(1000.0));
                }
                Rock::Capsule { a, b, radius } => {
                    self.inside(&f("a"), a.to_array(), w);
                    self.inside(&f("b"), b.to_array(), w);
                    self.range(f("radius"), radius, B::Ex(0.0), B::In(1000.0));
                }
                Rock::Box { center, half_extents, yaw_deg } => {
                    self.inside(&f("center"), center.to_array(), w);
                    self.vec3(&f("half_extents"), half_extents.to_array(), B::Ex(0.0), B::In(1000.0));
                    self.range(f("yaw_deg"), yaw_deg, B::In(-360.0), B::In(360.0));
                }
            }
        }
    }

    fn plants(&mut self, s: &Scene) {
        let w = &s.world;
        for (i, p) in s.plant.iter().enumerate() {
            let f = |k: &str| format!("plant[{i}].{k}");
            let [x, y] = p.position;
            let inside =
                self.coord(f("position[0]"), x, w.size[0]) & self.coord(f("position[1]"), y, w.size[1]);
            let depth = if inside { w.size[2] - w.seabed.height_at(w.size, x, y) } else { w.size[2] };
            if self.range(f("height"), p.height, B::Ex(0.0), B::In(10_000.0)) && p.height > depth {
                self.push(
                    Problem::new(
                        ErrorKind::OutOfRange,
                        f("height"),
                        format!("at most the water depth at the plant, {depth:.3} m"),
                    )
                    .found(format!("the number {}", num(p.height))),
                );
            }
            self.int_range(f("segments"), p.segments, 1, MAX_PLANT_SEGMENTS);
            self.int_range(f("fronds"), p.fronds, 0, MAX_PLANT_FRONDS);
            self.range(f("stiffness"), p.stiffness, B::Ex(0.0), B::In(100.0));
        }
    }

    fn food(&mut self, s: &Scene) {
        let fd = &s.food;
        self.range("food.respawn_per_minute", fd.respawn_per_minute, B::In(0.0), B::In(100_000.0));
        self.range("food.sink_speed", fd.sink_speed, B::In(-1.0), B::In(1.0));
        if let Some(r) = &fd.region {
            self.region("food.region", r, &s.world);
        }
    }

    fn hook(&mut self, s: &Scene) {
        let Some(h) = &s.hook else { return };
        let w = &s.world;
        let inside =
            self.coord("hook.x".into(), h.x, w.size[0]) & self.coord("hook.y".into(), h.y, w.size[1]);
        let water = w.size[2] - if inside { w.seabed.height_at(w.size, h.x, h.y) } else { 0.0 };
        // Which keys a step's action has is checked on the file's tables, before they are
        // read: a [`HookAction`] has exactly its action's fields.
        for (i, st) in h.script.iter().enumerate() {
            let f = |k: &str| format!("hook.script[{i}].{k}");
            let keys = self.tagged.step(i);
            self.out.extend(keys);
            let (depth, speed, seconds) = match *st {
                HookAction::Descend { depth, speed } => (Some(depth), Some(speed), None),
                HookAction::Wait { seconds } => (None, None, Some(seconds)),
                HookAction::Rise { speed } => (None, Some(speed), None),
            };
            if let Some(d) = depth {
                if self.range(f("depth"), d, B::Ex(0.0), B::In(10_000.0)) && d > water {
                    self.push(
                        Problem::new(
                            ErrorKind::OutsideWorld,
                            f("depth"),
                            format!("a depth above the seabed under the hook, at most {water:.3} m"),
                        )
                        .found(format!("the number {}", num(d))),
                    );
                }
            }
            if let Some(v) = speed {
                self.range(f("speed"), v, B::Ex(0.0), B::In(5.0));
            }
            if let Some(t) = seconds {
                self.range(f("seconds"), t, B::Ex(0.0), B::In(86_400.0));
            }
        }
    }

    fn life(&mut self, s: &Scene) {
        let Some(l) = &s.life else { return };
        self.range("life.mutation_rate", l.mutation_rate, B::In(0.0), B::In(1.0));
        self.range("life.mutation_sigma", l.mutation_sigma, B::In(0.0), B::In(1.0));
        self.int_range("life.eggs".into(), l.eggs, 1, 100);
        self.range("life.egg_spread", l.egg_spread, B::In(0.0), B::In(10.0));
        self.range("life.fertilize_radius", l.fertilize_radius, B::Ex(0.0), B::In(100.0));
        self.range("life.hatch_after", l.hatch_after, B::Ex(0.0), B::In(1e6));
        self.range("life.egg_life", l.egg_life, B::Ex(0.0), B::In(1e6));
        self.range("life.grow_after", l.grow_after, B::Ex(0.0), B::In(1e6));
        self.int_range("life.growth_stages".into(), l.growth_stages, 1, 20);
        self.range("life.larva_scale", l.larva_scale, B::In(0.3), B::In(1.0));
        self.range("life.starve_after", l.starve_after, B::Ex(0.0), B::In(1e6));
        self.limit("life.max_fish", u64::from(l.max_fish), MAX_FISHES, "fishes");
    }

    fn camera(&mut self, s: &Scene) {
        let mut last: Option<f64> = None;
        for (i, k) in s.camera.script.iter().enumerate() {
            let f = |n: &str| format!("camera.script[{i}].{n}");
            if self.range(f("time"), k.time, B::In(0.0), B::In(1e7)) {
                if let Some(t) = last.filter(|&t| k.time <= t) {
                    self.push(
                        Problem::new(
                            ErrorKind::Inconsistent,
                            f("time"),
                            format!("a time later than the previous keyframe's, {}", num(t)),
                        )
                        .found(format!("the number {}", num(k.time))),
                    );
                }
                last = Some(k.time);
            }
            let a = self.vec3(&f("position"), k.position, B::In(-1e6), B::In(1e6));
            let b = self.vec3(&f("look_at"), k.look_at, B::In(-1e6), B::In(1e6));
            if a && b && k.position == k.look_at {
                self.push(
                    Problem::new(
                        ErrorKind::InvalidValue,
                        f("look_at"),
                        "a point other than the camera's position",
                    )
                    .found(format!("{:?}", k.look_at)),
                );
            }
            self.range(f("fov_deg"), k.fov_deg, B::In(5.0), B::In(150.0));
        }
    }
}
