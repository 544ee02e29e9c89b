//! Frame payloads: the bytes of one [`Frame`] and back (layout in `docs/recording.md`).
//!
//! Fish and plant nodes are stored as a *node block*: the first node as three `f32`, then a
//! per-block step `s = 2^k` metres (one `i8`, `k`) chosen as the finest that holds every
//! other node's offset from the first in [`POSITION_BITS`]-bit signed integers, then those
//! integers bit-packed. Choosing `s` per block makes the error relative to the block's own
//! extent (the fish's length), with no fixed range to overflow; a block that no step in
//! `2^[STEP_EXPONENT_MIN, STEP_EXPONENT_MAX]` can hold (absurdly large, or non-finite) is
//! stored raw, exactly, behind an escape byte.

use super::lineage::LifeEntry;
use super::{Event, FishFrame, FoodFrame, Frame, HookFrame, PlantFrame, FISH_NODES};
use crate::genome::{Genome, Lineage};
use crate::species::{LightHabit, TemperatureHabit};
use crate::world::life::{Census, Death, LifeCounts, LifeRecord};

/// Bits per quantized node offset component.
pub const POSITION_BITS: u32 = 15;
/// Finest step exponent: offsets are never stored finer than `2^-48` m.
pub const STEP_EXPONENT_MIN: i8 = -48;
/// Coarsest step exponent; larger blocks are stored raw.
pub const STEP_EXPONENT_MAX: i8 = 48;

/// Largest quantized offset magnitude, 2^(bits−1) − 1.
const Q_MAX: i64 = (1 << (POSITION_BITS - 1)) - 1;
const Q_MASK: u64 = (1 << POSITION_BITS) - 1;
/// Step-exponent byte meaning "the block's other nodes follow as raw f32".
const ESCAPE: u8 = 0x80;

const FISH_ID_NEXT: u8 = 1;
const FISH_HAS_GENERATION: u8 = 2;
const FISH_HAS_SPECIES: u8 = 4;
const FISH_FLAGS_KNOWN: u8 = FISH_ID_NEXT | FISH_HAS_GENERATION | FISH_HAS_SPECIES;

/// Bytes of a quantized block of `n ≥ 1` nodes: base, step exponent, packed offsets.
const fn block_len(n: usize) -> usize {
    13 + ((n - 1) * 3 * POSITION_BITS as usize).div_ceil(8)
}

/// Smallest bytes one fish can take: flags, six code/state bytes, a quantized 23-node block.
const FISH_MIN_LEN: usize = 1 + 6 + block_len(FISH_NODES);

/// 2^k as an f64, exactly.
fn pow2(k: i32) -> f64 {
    f64::from_bits(((1023 + k) as u64) << 52)
}

/// The finest step exponent whose 15-bit range holds `max_offset`, or `None` when none does.
fn step_exponent(max_offset: f64) -> Option<i8> {
    let fits = |k: i32| max_offset <= Q_MAX as f64 * pow2(k);
    let (lo, hi) = (STEP_EXPONENT_MIN as i32, STEP_EXPONENT_MAX as i32);
    if !fits(hi) {
        // Also the path for NaN, which fits nothing.
        return None;
    }
    let mut k =
        if max_offset > 0.0 { ((max_offset / Q_MAX as f64).log2().ceil() as i32).clamp(lo, hi) } else { lo };
    // log2 may be off by one ulp either way; settle on the exact smallest k.
    while k < hi && !fits(k) {
        k += 1;
    }
    while k > lo && fits(k - 1) {
        k -= 1;
    }
    Some(k as i8)
}

/// Unsigned LEB128.
fn put_varint(out: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        out.push((v as u8) | 0x80);
        v >>= 7;
    }
    out.push(v as u8);
}

fn put_f32s(out: &mut Vec<u8>, p: &[f32; 3]) {
    for c in p {
        out.extend_from_slice(&c.to_le_bytes());
    }
}

fn put_nodes(out: &mut Vec<u8>, nodes: &[[f32; 3]]) {
    let Some((base, rest)) = nodes.split_first() else { return };
    put_f32s(out, base);
    let mut max_offset = 0.0f64;
    let mut finite = base.iter().all(|c| c.is_finite());
    for p in rest {
        for c in 0..3 {
            finite &= p[c].is_finite();
            max_offset = max_offset.max((p[c] as f64 - base[c] as f64).abs());
        }
    }
    let k = if finite { step_exponent(max_offset) } else { None };
    let Some(k) = k else {
        out.push(ESCAPE);
        for p in rest {
            put_f32s(out, p);
        }
        return;
    };
    out.push(k as u8);
    let s = pow2(k as i32);
    let (mut acc, mut bits) = (0u64, 0u32);
    for p in rest {
        for c in 0..3 {
            // Exact: f32 − f32 fits an f64, and dividing by a power of two only rescales.
            let q = ((p[c] as f64 - base[c] as f64) / s).round() as i64;
            acc |= ((q as u64) & Q_MASK) << bits;
            bits += POSITION_BITS;
            while bits >= 8 {
                out.push(acc as u8);
                acc >>= 8;
                bits -= 8;
            }
        }
    }
    if bits > 0 {
        out.push(acc as u8);
    }
}

/// A value in [0, 1] to the nearest 1/255; NaN is stored as 0.
fn unit_to_u8(v: f32) -> u8 {
    if v.is_nan() {
        0
    } else {
        (v.clamp(0.0, 1.0) * 255.0).round() as u8
    }
}

/// Appends the payload of `frame` to `out`.
pub(crate) fn encode_frame(frame: &Frame, out: &mut Vec<u8>) {
    // Fishes dominate a frame; reserving for them once keeps the per-byte pushes cheap.
    out.reserve(64 + frame.fishes.len() * (FISH_MIN_LEN + 4));
    out.extend_from_slice(&frame.step.to_le_bytes());
    out.extend_from_slice(&frame.time.to_le_bytes());

    put_varint(out, frame.fishes.len() as u64);
    let (mut next_id, mut prev_species) = (0u64, 0u16);
    for f in &frame.fishes {
        let mut flags = 0;
        if f.id as u64 == next_id {
            flags |= FISH_ID_NEXT;
        }
        if f.generation != 0 {
            flags |= FISH_HAS_GENERATION;
        }
        if f.species != prev_species {
            flags |= FISH_HAS_SPECIES;
        }
        out.push(flags);
        if flags & FISH_ID_NEXT == 0 {
            put_varint(out, f.id as u64);
        }
        if flags & FISH_HAS_GENERATION != 0 {
            put_varint(out, f.generation as u64);
        }
        if flags & FISH_HAS_SPECIES != 0 {
            put_varint(out, f.species as u64);
        }
        out.extend_from_slice(&[
            f.intention,
            f.behavior,
            f.motor,
            unit_to_u8(f.hunger),
            unit_to_u8(f.libido),
            unit_to_u8(f.fear),
        ]);
        put_nodes(out, &f.nodes);
        next_id = f.id as u64 + 1;
        prev_species = f.species;
    }

    put_varint(out, frame.plants.len() as u64);
    for p in &frame.plants {
        put_varint(out, p.id as u64);
        put_varint(out, p.nodes.len() as u64);
        put_nodes(out, &p.nodes);
    }

    put_varint(out, frame.food.len() as u64);
    for f in &frame.food {
        put_varint(out, f.id as u64);
        put_f32s(out, &f.pos);
    }

    match &frame.hook {
        None => out.push(0),
        Some(h) => {
            out.push(1);
            put_f32s(out, &h.line_top);
            put_f32s(out, &h.hook);
            put_varint(out, h.hooked_fish.map_or(0, |id| id as u64 + 1));
        }
    }

    put_varint(out, frame.events.len() as u64);
    for e in &frame.events {
        let (tag, ids, codes): (u8, &[u32], &[u8]) = match e {
            Event::FoodEaten { fish, food } => (1, &[*fish, *food], &[]),
            Event::PreyEaten { predator, prey } => (2, &[*predator, *prey], &[]),
            Event::Hooked { fish } => (3, &[*fish], &[]),
            Event::IntentionChanged { fish, from, to } => (4, &[*fish], &[*from, *to]),
            Event::CourtshipStage { fish, stage } => (5, &[*fish], &[*stage]),
            Event::Mated { male, female } => (6, &[*male, *female], &[]),
            Event::NonfiniteReset { fish } => (7, &[*fish], &[]),
            Event::ObstaclePenetration { fish } => (8, &[*fish], &[]),
            Event::FishInterpenetration { a, b } => (9, &[*a, *b], &[]),
        };
        out.push(tag);
        for &id in ids {
            put_varint(out, id as u64);
        }
        out.extend_from_slice(codes);
    }

    // Version 2: the life section.
    put_varint(out, frame.life.len() as u64);
    for e in &frame.life {
        put_life_entry(out, e);
    }
}

fn put_f64(out: &mut Vec<u8>, v: f64) {
    out.extend_from_slice(&v.to_le_bytes());
}

/// The genome's continuous genes in the order a recording stores them.
const GENOME_F64S: usize = 14;

fn light_code(h: LightHabit) -> u8 {
    match h {
        LightHabit::Indifferent => 0,
        LightHabit::Bright => 1,
        LightHabit::Dark => 2,
    }
}

fn temperature_code(h: TemperatureHabit) -> u8 {
    match h {
        TemperatureHabit::Indifferent => 0,
        TemperatureHabit::Warm => 1,
        TemperatureHabit::Cold => 2,
    }
}

fn death_code(d: Death) -> u8 {
    match d {
        Death::Eaten => 0,
        Death::Starved => 1,
    }
}

fn put_life_entry(out: &mut Vec<u8>, e: &LifeEntry) {
    match e {
        LifeEntry::Born { fish, record } => {
            out.push(1);
            put_varint(out, fish.map_or(0, |f| f as u64 + 1));
            put_varint(out, record.species as u64);
            out.push(u8::from(record.male));
            let l = &record.lineage;
            put_varint(out, l.serial);
            match l.parents {
                None => out.push(0),
                Some([m, f]) => {
                    out.push(1);
                    put_varint(out, m);
                    put_varint(out, f);
                }
            }
            put_varint(out, l.generation as u64);
            put_f64(out, l.born);
            out.push(l.stage);
            put_f64(out, l.starving);
            let g = &l.genome;
            put_varint(out, GENOME_F64S as u64);
            let b = g.sensitivity_box;
            let c = g.color;
            for v in [
                g.length_scale,
                c[0],
                c[1],
                c[2],
                g.f0,
                g.f1,
                g.r,
                g.persistence,
                g.p0,
                g.p1,
                b[0],
                b[1],
                b[2],
                g.swim_gain,
            ] {
                put_f64(out, v);
            }
            out.extend_from_slice(&[
                g.pattern,
                light_code(g.likes_light),
                temperature_code(g.likes_temperature),
                u8::from(g.schools),
            ]);
        }
        LifeEntry::Died { serial, time, death } => {
            out.push(2);
            put_varint(out, *serial);
            put_f64(out, *time);
            out.push(death_code(*death));
        }
        LifeEntry::Census(c) => {
            out.push(3);
            put_f64(out, c.time);
            for v in [c.alive, c.larvae, c.others, c.eggs, c.food, c.max_generation] {
                put_varint(out, v as u64);
            }
            put_f64(out, c.mean_generation);
        }
        LifeEntry::Counts(c) => {
            out.push(4);
            let v = life_counts(c);
            put_varint(out, v.len() as u64);
            for x in v {
                put_varint(out, x);
            }
        }
    }
}

/// Life's counts in the order a recording stores them.
fn life_counts(c: &LifeCounts) -> [u64; 10] {
    [
        c.spawnings,
        c.eggs_laid,
        c.eggs_fertilized,
        c.eggs_eaten,
        c.eggs_decayed,
        c.eggs_crowded,
        c.hatched,
        c.grown,
        c.starved,
        c.eaten,
    ]
}

/// Where in a payload decoding failed, and why.
#[derive(Debug)]
pub(crate) struct DecodeError {
    /// Byte offset within the payload.
    pub at: usize,
    pub what: String,
}

type Decoded<T> = Result<T, DecodeError>;

struct Cursor<'a> {
    buf: &'a [u8],
    pos: usize,
}

impl<'a> Cursor<'a> {
    fn err<T>(&self, at: usize, what: impl Into<String>) -> Decoded<T> {
        Err(DecodeError { at, what: what.into() })
    }

    fn remaining(&self) -> usize {
        self.buf.len() - self.pos
    }

    fn take(&mut self, n: usize, what: &str) -> Decoded<&'a [u8]> {
        if self.remaining() < n {
            return self
                .err(self.pos, format!("{what}: needs {n} bytes, {} left in the frame", self.remaining()));
        }
        let s = &self.buf[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }

    fn u8(&mut self, what: &str) -> Decoded<u8> {
        Ok(self.take(1, what)?[0])
    }

    fn f32x3(&mut self, what: &str) -> Decoded<[f32; 3]> {
        let b = self.take(12, what)?;
        let c = |i: usize| f32::from_le_bytes([b[4 * i], b[4 * i + 1], b[4 * i + 2], b[4 * i + 3]]);
        Ok([c(0), c(1), c(2)])
    }

    fn u64le(&mut self, what: &str) -> Decoded<u64> {
        let b = self.take(8, what)?;
        Ok(u64::from_le_bytes(b.try_into().expect("take returned 8 bytes")))
    }

    fn varint(&mut self, what: &str) -> Decoded<u64> {
        let start = self.pos;
        let mut v = 0u64;
        for i in 0..10 {
            let b = self.u8(what)?;
            // The tenth byte may carry only the top bit of a u64.
            if i == 9 && b > 1 {
                return self.err(start, format!("{what}: varint overflows 64 bits"));
            }
            v |= ((b & 0x7f) as u64) << (7 * i);
            if b & 0x80 == 0 {
                return Ok(v);
            }
        }
        self.err(start, format!("{what}: varint longer than 10 bytes"))
    }

    fn var_u32(&mut self, what: &str) -> Decoded<u32> {
        let start = self.pos;
        let v = self.varint(what)?;
        u32::try_from(v).or_else(|_| self.err(start, format!("{what}: {v} does not fit 32 bits")))
    }

    /// A count of items that each take at least `min_len` bytes, checked against what is
    /// left so that a corrupt count cannot ask for a huge allocation.
    fn count(&mut self, what: &str, min_len: usize) -> Decoded<usize> {
        let start = self.pos;
        let n = self.varint(what)?;
        let room = self.remaining() / min_len.max(1);
        if n > room as u64 {
            return self.err(start, format!("{what} {n} cannot fit in the {} bytes left", self.remaining()));
        }
        Ok(n as usize)
    }

    fn nodes_into(&mut self, out: &mut [[f32; 3]], what: &str) -> Decoded<()> {
        let Some((base, rest)) = out.split_first_mut() else { return Ok(()) };
        *base = self.f32x3(what)?;
        let at = self.pos;
        let k = self.u8(what)?;
        if k == ESCAPE {
            for p in rest {
                *p = self.f32x3(what)?;
            }
            return Ok(());
        }
        let k = k as i8;
        if !(STEP_EXPONENT_MIN..=STEP_EXPONENT_MAX).contains(&k) {
            return self.err(
                at,
                format!("{what}: step exponent {k} outside [{STEP_EXPONENT_MIN}, {STEP_EXPONENT_MAX}]"),
            );
        }
        let s = pow2(k as i32);
        let packed = self.take((rest.len() * 3 * POSITION_BITS as usize).div_ceil(8), what)?;
        let (mut acc, mut bits, mut bytes) = (0u64, 0u32, packed.iter());
        for p in rest.iter_mut() {
            for c in 0..3 {
                while bits < POSITION_BITS {
                    acc |= (*bytes.next().expect("packed length covers every offset") as u64) << bits;
                    bits += 8;
                }
                let raw = (acc & Q_MASK) as i64;
                acc >>= POSITION_BITS;
                bits -= POSITION_BITS;
                let q = if raw > Q_MAX { raw - (1 << POSITION_BITS) } else { raw };
                p[c] = (base[c] as f64 + q as f64 * s) as f32;
            }
        }
        if acc != 0 {
            return self
                .err(self.pos - 1, format!("{what}: padding bits of the packed offsets are not zero"));
        }
        Ok(())
    }
}

/// Step and time of a payload: its first 16 bytes.
pub(crate) fn peek_step_time(payload: &[u8]) -> Option<(u64, f64)> {
    let step = u64::from_le_bytes(payload.get(0..8)?.try_into().ok()?);
    let time = f64::from_le_bytes(payload.get(8..16)?.try_into().ok()?);
    Some((step, time))
}

/// The frame held by a payload of the format's current version. Every byte must be used.
pub(crate) fn decode_frame(payload: &[u8]) -> Decoded<Frame> {
    decode_frame_of(payload, super::FORMAT_VERSION)
}

/// The frame held by a payload of format `version` (1: no life section). Every byte must be
/// used.
pub(crate) fn decode_frame_of(payload: &[u8], version: u16) -> Decoded<Frame> {
    let mut cur = Cursor { buf: payload, pos: 0 };
    let step = cur.u64le("step")?;
    let time = f64::from_bits(cur.u64le("time")?);

    let n = cur.count("fish count", FISH_MIN_LEN)?;
    let mut fishes = Vec::with_capacity(n);
    let (mut next_id, mut species) = (0u64, 0u16);
    for i in 0..n {
        let at = cur.pos;
        let flags = cur.u8("fish flags")?;
        if flags & !FISH_FLAGS_KNOWN != 0 {
            return cur.err(at, format!("fish {i}: unknown flag bits {flags:#04x}"));
        }
        let id = if flags & FISH_ID_NEXT != 0 {
            u32::try_from(next_id).or_else(|_| cur.err(at, format!("fish {i}: next id overflows 32 bits")))?
        } else {
            cur.var_u32("fish id")?
        };
        let generation = if flags & FISH_HAS_GENERATION != 0 { cur.var_u32("fish generation")? } else { 0 };
        if flags & FISH_HAS_SPECIES != 0 {
            let at = cur.pos;
            let v = cur.varint("fish species")?;
            species = u16::try_from(v)
                .or_else(|_| cur.err(at, format!("fish {i}: species {v} does not fit 16 bits")))?;
        }
        let c = cur.take(6, "fish codes")?;
        let unit = |b: u8| b as f32 / 255.0;
        let mut nodes = [[0.0f32; 3]; FISH_NODES];
        cur.nodes_into(&mut nodes, "fish nodes")?;
        fishes.push(FishFrame {
            id,
            generation,
            species,
            nodes,
            intention: c[0],
            behavior: c[1],
            motor: c[2],
            hunger: unit(c[3]),
            libido: unit(c[4]),
            fear: unit(c[5]),
        });
        next_id = id as u64 + 1;
    }

    let n = cur.count("plant count", 2)?;
    let mut plants = Vec::with_capacity(n);
    for _ in 0..n {
        let id = cur.var_u32("plant id")?;
        let at = cur.pos;
        let len = cur.varint("plant node count")?;
        // The cheapest nodes are quantized ones; check against that before allocating.
        if len > 0 && (len > cur.remaining() as u64 || block_len(len as usize) > cur.remaining()) {
            return cur
                .err(at, format!("plant node count {len} cannot fit in the {} bytes left", cur.remaining()));
        }
        let mut nodes = vec![[0.0f32; 3]; len as usize];
        cur.nodes_into(&mut nodes, "plant nodes")?;
        plants.push(PlantFrame { id, nodes });
    }

    let n = cur.count("food count", 13)?;
    let mut food = Vec::with_capacity(n);
    for _ in 0..n {
        let id = cur.var_u32("food id")?;
        food.push(FoodFrame { id, pos: cur.f32x3("food position")? });
    }

    let at = cur.pos;
    let hook = match cur.u8("hook tag")? {
        0 => None,
        1 => {
            let line_top = cur.f32x3("hook line top")?;
            let hook = cur.f32x3("hook position")?;
            let at = cur.pos;
            let hooked_fish = match cur.varint("hooked fish")? {
                0 => None,
                v => Some(
                    u32::try_from(v - 1).or_else(|_| cur.err(at, "hooked fish id does not fit 32 bits"))?,
                ),
            };
            Some(HookFrame { line_top, hook, hooked_fish })
        }
        t => return cur.err(at, format!("hook tag {t} is neither 0 nor 1")),
    };

    let n = cur.count("event count", 2)?;
    let mut events = Vec::with_capacity(n);
    for _ in 0..n {
        let at = cur.pos;
        let id = |cur: &mut Cursor, what: &str| cur.var_u32(what);
        let e = match cur.u8("event tag")? {
            1 => Event::FoodEaten { fish: id(&mut cur, "event fish")?, food: id(&mut cur, "event food")? },
            2 => Event::PreyEaten {
                predator: id(&mut cur, "event predator")?,
                prey: id(&mut cur, "event prey")?,
            },
            3 => Event::Hooked { fish: id(&mut cur, "event fish")? },
            4 => Event::IntentionChanged {
                fish: id(&mut cur, "event fish")?,
                from: cur.u8("event intention")?,
                to: cur.u8("event intention")?,
            },
            5 => Event::CourtshipStage { fish: id(&mut cur, "event fish")?, stage: cur.u8("event stage")? },
            6 => Event::Mated { male: id(&mut cur, "event male")?, female: id(&mut cur, "event female")? },
            7 => Event::NonfiniteReset { fish: id(&mut cur, "event fish")? },
            8 => Event::ObstaclePenetration { fish: id(&mut cur, "event fish")? },
            9 => {
                Event::FishInterpenetration { a: id(&mut cur, "event fish")?, b: id(&mut cur, "event fish")? }
            }
            t => return cur.err(at, format!("unknown event tag {t}")),
        };
        events.push(e);
    }

    let mut life = Vec::new();
    if version >= 2 {
        let n = cur.count("life entry count", 2)?;
        life.reserve(n);
        for _ in 0..n {
            life.push(life_entry(&mut cur)?);
        }
    }

    if cur.remaining() != 0 {
        let after = if version >= 2 { "the life section" } else { "the events" };
        return cur.err(cur.pos, format!("{} unexpected bytes after {after}", cur.remaining()));
    }
    Ok(Frame { step, time, fishes, plants, food, hook, events, life })
}

fn life_entry(cur: &mut Cursor) -> Decoded<LifeEntry> {
    let f64_ = |cur: &mut Cursor, what: &str| cur.u64le(what).map(f64::from_bits);
    let at = cur.pos;
    Ok(match cur.u8("life entry tag")? {
        1 => {
            let at = cur.pos;
            let fish = match cur.varint("born fish")? {
                0 => None,
                v => {
                    Some(u32::try_from(v - 1).or_else(|_| cur.err(at, "born fish id does not fit 32 bits"))?)
                }
            };
            let species = cur.var_u32("born species")? as usize;
            let male = match cur.u8("born sex")? {
                0 => false,
                1 => true,
                b => return cur.err(cur.pos - 1, format!("born sex {b} is neither 0 nor 1")),
            };
            let serial = cur.varint("born serial")?;
            let at = cur.pos;
            let parents = match cur.u8("born parents tag")? {
                0 => None,
                1 => Some([cur.varint("born mother")?, cur.varint("born father")?]),
                t => return cur.err(at, format!("born parents tag {t} is neither 0 nor 1")),
            };
            let generation = cur.var_u32("born generation")?;
            let born = f64_(cur, "born time")?;
            let stage = cur.u8("born stage")?;
            let starving = f64_(cur, "born starving")?;
            let at = cur.pos;
            let n = cur.varint("genome gene count")?;
            if n != GENOME_F64S as u64 {
                return cur.err(at, format!("genome gene count {n} is not {GENOME_F64S}"));
            }
            let mut v = [0.0; GENOME_F64S];
            for x in &mut v {
                *x = f64_(cur, "genome gene")?;
            }
            let at = cur.pos;
            let d = cur.take(4, "genome codes")?;
            let likes_light = match d[1] {
                0 => LightHabit::Indifferent,
                1 => LightHabit::Bright,
                2 => LightHabit::Dark,
                c => return cur.err(at + 1, format!("genome light habit {c} is not 0, 1 or 2")),
            };
            let likes_temperature = match d[2] {
                0 => TemperatureHabit::Indifferent,
                1 => TemperatureHabit::Warm,
                2 => TemperatureHabit::Cold,
                c => return cur.err(at + 2, format!("genome temperature habit {c} is not 0, 1 or 2")),
            };
            let schools = match d[3] {
                0 => false,
                1 => true,
                c => return cur.err(at + 3, format!("genome schooling {c} is neither 0 nor 1")),
            };
            let genome = Genome {
                length_scale: v[0],
                color: [v[1], v[2], v[3]],
                pattern: d[0],
                likes_light,
                likes_temperature,
                schools,
                f0: v[4],
                f1: v[5],
                r: v[6],
                persistence: v[7],
                p0: v[8],
                p1: v[9],
                sensitivity_box: [v[10], v[11], v[12]],
                swim_gain: v[13],
            };
            let lineage = Lineage { serial, parents, generation, born, genome, stage, starving };
            LifeEntry::Born {
                fish,
                record: LifeRecord { lineage, species, male, died: None, death: None, children: 0 },
            }
        }
        2 => {
            let serial = cur.varint("died serial")?;
            let time = f64_(cur, "died time")?;
            let at = cur.pos;
            let death = match cur.u8("died cause")? {
                0 => Death::Eaten,
                1 => Death::Starved,
                c => return cur.err(at, format!("died cause {c} is neither 0 (eaten) nor 1 (starved)")),
            };
            LifeEntry::Died { serial, time, death }
        }
        3 => {
            let time = f64_(cur, "census time")?;
            let mut v = [0u32; 6];
            for x in &mut v {
                *x = cur.var_u32("census count")?;
            }
            let mean_generation = f64_(cur, "census mean generation")?;
            LifeEntry::Census(Census {
                time,
                alive: v[0],
                larvae: v[1],
                others: v[2],
                eggs: v[3],
                food: v[4],
                max_generation: v[5],
                mean_generation,
            })
        }
        4 => {
            let at = cur.pos;
            let n = cur.varint("life count count")?;
            if n != 10 {
                return cur.err(at, format!("life count count {n} is not 10"));
            }
            let mut v = [0u64; 10];
            for x in &mut v {
                *x = cur.varint("life count")?;
            }
            LifeEntry::Counts(LifeCounts {
                spawnings: v[0],
                eggs_laid: v[1],
                eggs_fertilized: v[2],
                eggs_eaten: v[3],
                eggs_decayed: v[4],
                eggs_crowded: v[5],
                hatched: v[6],
                grown: v[7],
                starved: v[8],
                eaten: v[9],
            })
        }
        t => return cur.err(at, format!("unknown life entry tag {t}")),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_exponent_is_the_finest_that_holds_the_offset() {
        for &m in &[1e-12, 1e-3, 0.3, 1.0, 16383.0, 16383.5, 1e9] {
            let k = step_exponent(m).unwrap() as i32;
            assert!(m <= Q_MAX as f64 * pow2(k), "{m} does not fit k={k}");
            assert!(k == STEP_EXPONENT_MIN as i32 || m > Q_MAX as f64 * pow2(k - 1), "{m}: k={k} not finest");
        }
        assert_eq!(step_exponent(0.0), Some(STEP_EXPONENT_MIN));
        assert_eq!(step_exponent(f64::NAN), None);
        assert_eq!(step_exponent(1e30), None);
    }

    #[test]
    fn varint_round_trips_at_the_edges() {
        for &v in &[0u64, 1, 127, 128, 16383, 16384, u32::MAX as u64, u64::MAX] {
            let mut b = Vec::new();
            put_varint(&mut b, v);
            let mut c = Cursor { buf: &b, pos: 0 };
            assert_eq!(c.varint("v").unwrap(), v);
            assert_eq!(c.remaining(), 0);
        }
        let mut c = Cursor { buf: &[0xff; 11], pos: 0 };
        assert!(c.varint("v").is_err());
    }

    #[test]
    fn a_first_version_payload_has_no_life_section_and_is_read_as_such() {
        let frame = Frame {
            step: 7,
            time: 0.5,
            events: vec![Event::Hooked { fish: 3 }],
            life: vec![LifeEntry::Died { serial: 4, time: 0.25, death: Death::Eaten }],
            ..Frame::default()
        };
        let mut v2 = Vec::new();
        encode_frame(&frame, &mut v2);
        assert_eq!(decode_frame_of(&v2, 2).unwrap(), frame);
        // The same frame as version 1 wrote it: everything up to the events.
        let without_life = Frame { life: Vec::new(), ..frame.clone() };
        let mut v1 = Vec::new();
        encode_frame(&without_life, &mut v1);
        v1.pop(); // the life section's count, 0
        assert_eq!(decode_frame_of(&v1, 1).unwrap(), without_life);
        // A version 2 payload read as version 1 has bytes left after its events.
        let e = decode_frame_of(&v2, 1).unwrap_err();
        assert!(e.what.contains("unexpected bytes after the events"), "{}", e.what);
    }
}
