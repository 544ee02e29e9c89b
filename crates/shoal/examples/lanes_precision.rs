//! What single precision would buy the body kernel, measured on its shape: one local/global
//! iteration (`body::lanes`) of 91 springs over 23 nodes — a square root and a division a
//! spring, then the dense 23 × 23 global product — written once for `f64x4` (four bodies a
//! vector, as shipped) and once for `f32x8` (eight), on the same synthetic body, timed in turn.
//! Not the shipped kernel (its springs, matrix and rest lengths are the species'), and no
//! statement on accuracy: `f32` positions would have to be taken relative to each body
//! (a 126 m reef has an `f32` spacing of 8 µm, 0.04% of a 0.02 m spring) and the energy bound's
//! sums kept in double. `cargo run --release --example lanes_precision [ROUNDS]`.

use std::time::Instant;

use wide::{f32x8, f64x4};

const N: usize = 23;
const S: usize = 91;

macro_rules! iteration {
    ($name:ident, $l:ty, $f:ty) => {
        /// One local step (each spring projected onto its rest length) and the global product.
        #[inline(never)]
        #[allow(clippy::too_many_arguments)]
        fn $name(
            ends: &[(usize, usize); S],
            c: &[$f; S],
            rest: &[$l; S],
            inv: &[$f],
            mass: &[$f; N],
            y: &[[$l; 3]; N],
            xk: &mut [[$l; 3]; N],
        ) {
            let mut rhs = [[<$l>::ZERO; 3]; N];
            for i in 0..N {
                for d in 0..3 {
                    rhs[i][d] = y[i][d] * <$l>::splat(mass[i]);
                }
            }
            for s in 0..S {
                let (a, b) = ends[s];
                let r = [xk[b][0] - xk[a][0], xk[b][1] - xk[a][1], xk[b][2] - xk[a][2]];
                let len = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
                let k = <$l>::splat(c[s]) * rest[s] / len;
                for d in 0..3 {
                    rhs[a][d] -= r[d] * k;
                    rhs[b][d] += r[d] * k;
                }
            }
            for i in 0..N {
                let row = &inv[i * N..(i + 1) * N];
                let mut acc = [<$l>::ZERO; 3];
                for j in 0..N {
                    let w = <$l>::splat(row[j]);
                    for d in 0..3 {
                        acc[d] += rhs[j][d] * w;
                    }
                }
                xk[i] = acc;
            }
        }
    };
}

iteration!(iteration_f64x4, f64x4, f64);
iteration!(iteration_f32x8, f32x8, f32);

fn main() {
    let rounds: usize = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(3);
    // A body-like synthetic system: node positions along a 0.2 m axis, springs between nearby
    // nodes at their rest lengths, an inverse that keeps the iteration bounded.
    let pos = |i: usize| [0.2 * i as f64 / N as f64, 0.01 * (i % 4) as f64, 0.01 * (i % 3) as f64];
    let ends: [(usize, usize); S] = std::array::from_fn(|s| (s % N, (s % N + 1 + s / N) % N));
    let rest64: [f64; S] = std::array::from_fn(|s| {
        let (p, q) = (pos(ends[s].0), pos(ends[s].1));
        ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
    });
    let c64 = [1e-3; S];
    let inv64: Vec<f64> = (0..N * N).map(|k| if k % (N + 1) == 0 { 0.9 } else { 0.1 / N as f64 }).collect();
    let mass64 = [1.0; N];
    let y64: [[f64x4; 3]; N] = std::array::from_fn(|i| pos(i).map(f64x4::splat));
    let (c32, inv32, mass32) =
        (c64.map(|v| v as f32), inv64.iter().map(|&v| v as f32).collect::<Vec<_>>(), [1.0f32; N]);
    let y32: [[f32x8; 3]; N] = std::array::from_fn(|i| pos(i).map(|v| f32x8::splat(v as f32)));
    let (rest64, rest32) = (rest64.map(f64x4::splat), rest64.map(|v| f32x8::splat(v as f32)));
    let iters = 1_000_000;
    println!("one local/global iteration, ns per body (best of {rounds} rounds)");
    // Nanoseconds a body of `iters` calls of `step`, each for `lanes` bodies.
    let time = |lanes: usize, step: &mut dyn FnMut()| {
        let t = Instant::now();
        for _ in 0..iters {
            step();
        }
        t.elapsed().as_secs_f64() * 1e9 / (iters * lanes) as f64
    };
    let (mut best64, mut best32) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..rounds {
        let (mut x64, mut x32) = (y64, y32);
        best64 = best64.min(time(4, &mut || {
            iteration_f64x4(&ends, &c64, &rest64, &inv64, &mass64, &y64, &mut x64);
            std::hint::black_box(&mut x64);
        }));
        best32 = best32.min(time(8, &mut || {
            iteration_f32x8(&ends, &c32, &rest32, &inv32, &mass32, &y32, &mut x32);
            std::hint::black_box(&mut x32);
        }));
    }
    println!("f64x4 (shipped layout): {best64:.1}\nf32x8: {best32:.1}\nratio: {:.2}", best64 / best32);
}
