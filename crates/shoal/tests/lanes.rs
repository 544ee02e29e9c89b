//! The batched body kernels (`body::lanes`, `hydro::lanes`) against the scalar step they
//! replace in the world: for every batch size from one to eight bodies, with bodies of
//! different swimming states, contractions and currents in one batch, in the single- and the
//! double-precision implicit stage, every node position and velocity must be bit for bit the
//! scalar one after hundreds of steps.

use glam::DVec3;
use shoal::body::integrate::External;
use shoal::body::lanes::{step_lanes, LaneScratch, BATCH, LANES};
use shoal::body::{self, BodyFrame, BodyState, StepScratch};
use shoal::hydro::lanes::add_face_forces_lanes;
use shoal::hydro::{add_face_forces, add_fin_forces, FinCommand};
use shoal::motor::calibrate;
use shoal::world::Species;

/// A deterministic stream in [−1, 1) (an LCG: the test needs variety, not statistics).
struct Stream(u64);
impl Stream {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

/// Eight different bodies: cruising at different speeds, perturbed, with their own currents.
fn bodies(sp: &Species) -> Vec<(BodyState, DVec3, FinCommand)> {
    let mut r = Stream(1994);
    [0.25, 0.55, 0.8, 1.0, 0.4, 0.9, 0.65, 0.3]
        .iter()
        .map(|&speed| {
            let s = calibrate::cruising(sp, speed);
            let mut st = s.body.clone();
            for v in st.v.iter_mut() {
                *v += DVec3::new(r.next(), r.next(), r.next()) * 0.02;
            }
            for c in st.contraction.iter_mut() {
                *c = (*c + 0.2 * r.next()).clamp(0.0, 1.0);
            }
            let current = DVec3::new(r.next(), r.next(), 0.2 * r.next()) * 0.05;
            let fins = FinCommand { left: 1.4 + 0.3 * r.next(), right: 1.6, yaw: 0.3 * r.next(), brake: 0.2 };
            (st, current, fins)
        })
        .collect()
}

fn scalar_forces(sp: &Species, st: &BodyState, current: DVec3, fins: &FinCommand) -> External {
    let mut ext = External { current, ..External::default() };
    add_face_forces(&sp.body, st, |_| current, Some(sp.body.integrator.dt), &mut ext);
    let frame = BodyFrame::of(&sp.body, st);
    let vrel = body::frame::com_velocity(&sp.body, st) - current;
    add_fin_forces(&sp.body, &frame, vrel, fins, &mut ext.fins);
    ext
}

#[test]
fn batched_forces_and_steps_are_bit_for_bit_the_scalar_ones() {
    for single in [true, false] {
        let mut sp = Species::default_species();
        sp.body.integrator.single_precision = single;
        compare(&sp);
    }
}

fn compare(sp: &Species) {
    let start = bodies(sp);
    let dt = sp.body.integrator.dt;
    let precision = if sp.body.integrator.single_precision { "single" } else { "double" };
    for n in 1..=BATCH {
        let mut scalar: Vec<BodyState> = start[..n].iter().map(|b| b.0.clone()).collect();
        let mut batched = scalar.clone();
        let (mut scratch, mut lanes) = (StepScratch::default(), LaneScratch::default());
        for step in 0..300 {
            for (k, st) in scalar.iter_mut().enumerate() {
                let ext = scalar_forces(sp, st, start[k].1, &start[k].2);
                body::step(&sp.body, st, &ext, &mut scratch);
            }
            let mut exts: Vec<External> = vec![External::default(); n];
            // The face forces four lanes at a time, as the world computes them.
            for q in (0..n).step_by(LANES) {
                let m = (n - q).min(LANES);
                let refs: Vec<&BodyState> = batched[q..q + m].iter().collect();
                let currents: [DVec3; LANES] = std::array::from_fn(|k| start[q + k.min(m - 1)].1);
                add_face_forces_lanes(&sp.body, &refs, &currents, dt, &mut exts[q..q + m]);
            }
            for (k, (e, st)) in exts.iter_mut().zip(&batched).enumerate() {
                let frame = BodyFrame::of(&sp.body, st);
                let vrel = body::frame::com_velocity(&sp.body, st) - start[k].1;
                add_fin_forces(&sp.body, &frame, vrel, &start[k].2, &mut e.fins);
                // The energy bound's allowance in the water's frame (its `Momenta`).
                e.current = start[k].1;
            }
            let mut refs: Vec<&mut BodyState> = batched.iter_mut().collect();
            step_lanes(&sp.body, &mut refs, &exts, &mut lanes);
            for k in 0..n {
                assert_eq!(
                    batched[k], scalar[k],
                    "{precision}, batch of {n}: body {k} differs at step {step}"
                );
            }
        }
        // The bodies really moved and the energy bound had work to do (it clamps 31 of the
        // 300 steps of body 0), so the comparison covered the kernel's branches.
        let clamps: u64 = batched.iter().map(|b| b.energy.clamps).sum();
        assert!(clamps > 0, "{precision}: the energy bound never clamped: its branch went untested");
        let moved = batched[0].x[0].distance(start[0].0.x[0]);
        assert!(moved > 0.05, "{precision}: body 0 moved only {moved} m");
    }
}
