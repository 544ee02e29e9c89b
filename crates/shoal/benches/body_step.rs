//! Criterion benches of one fish's step, stage by stage and whole.

use criterion::{criterion_group, criterion_main, Criterion};
use glam::DVec3;
use shoal::body::integrate::External;
use shoal::body::{self, BodyFrame, StepScratch};
use shoal::hydro::fish_forces;
use shoal::motor::{self, calibrate};
use shoal::world::Species;

fn bench_body_step(c: &mut Criterion) {
    let sp = Species::default_species();
    let cruising = calibrate::cruising(&sp, 1.0);
    let dt = sp.body.integrator.dt;

    c.bench_function("fish step (motor + forces + integrate)", |b| {
        let mut s = cruising.clone();
        b.iter(|| s.step());
    });

    c.bench_function("forces: face forces and fins", |b| {
        let st = cruising.body.clone();
        let fins = shoal::hydro::FinCommand::default();
        let mut ext = External::default();
        b.iter(|| fish_forces(&sp.body, &st, &fins, DVec3::ZERO, Some(dt), &mut ext));
    });

    c.bench_function("integrate: prefactored step", |b| {
        let mut st = cruising.body.clone();
        let mut ext = External::default();
        fish_forces(&sp.body, &st, &Default::default(), DVec3::ZERO, Some(dt), &mut ext);
        let mut scratch = StepScratch::default();
        b.iter(|| body::step(&sp.body, &mut st, &ext, &mut scratch));
    });

    c.bench_function("motor: controllers", |b| {
        let mut s = cruising.clone();
        let frame = BodyFrame::of(&sp.body, &s.body);
        b.iter(|| {
            motor::motor_step(
                &sp.motor,
                &sp.body,
                &mut s.motor,
                &frame,
                dt,
                &mut s.body.contraction,
                &mut s.body.white,
            )
        });
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(2));
    targets = bench_body_step
}
criterion_main!(benches);
