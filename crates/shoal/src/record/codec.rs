//! Frame payloads: the bytes of one [`Frame`] and back (layout in `docs/recording.md`).
//!
//! Fish and plant nodes are stored as a *node block*: the first node as three `f32`, then a
//! per-block step `s = 2^k` metres (one `i8`, `k`) chosen as the finest that holds every
//! other node's offset from the first in [`POSITION_BITS`]-bit signed integers, then those
//! integers bit-packed. Choosing `s` per block makes the error relative to the block's own
//! extent (the fish's length), with no fixed range to overflow; a block that no step in
//! `2^[STEP_EXPONENT_MIN, STEP_EXPONENT_MAX]` can hold (absurdly large, or non-finite) is
//! stored raw, exactly, behind an escape byte.

use super::{Event, FishFrame, FoodFrame, Frame, HookFrame, PlantFrame, FISH_NODES};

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

/// The frame held by a payload. Every byte must be used.
pub(crate) fn decode_frame(payload: &[u8]) -> Decoded<Frame> {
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

    if cur.remaining() != 0 {
        return cur.err(cur.pos, format!("{} unexpected bytes after the events", cur.remaining()));
    }
    Ok(Frame { step, time, fishes, plants, food, hook, events })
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
}
