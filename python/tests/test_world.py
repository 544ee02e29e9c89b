"""The World class against the simulation it wraps: state arrays, steering, snapshots,
recordings and errors."""

import json
import math
import subprocess

import numpy as np
import pytest

import shoal


def test_school_arrays_agree_with_the_run_summary(scenes):
    # The closing figure of the Python issue: 16 fishes, and the school measured from the
    # arrays over the second half equals the summary's (which measures recorded frames,
    # quantized to ~1e-5 m, hence the tolerance).
    duration = 4.0
    world = shoal.World.from_scene(scenes / "school.toml")
    assert world.nodes.shape == (16, 23, 3)
    steps = round(duration / world.dt)
    pol, nn = [], []
    for k in range(steps):
        world.step()
        if k >= steps // 2:
            pol.append(shoal.polarization(world.nodes))
            nn.append(shoal.nearest_neighbour_bl(world.nodes, world.body_length))
    s = shoal.run(scenes / "school.toml", duration=duration)
    assert s["steps"] == steps and s["fish"] == 16
    assert abs(np.mean(pol) - s["school"]["polarization_mean"]) < 1e-4
    assert abs(np.mean(nn) - s["school"]["nn_distance_bl_mean"]) < 1e-4


def test_run_matches_the_command_line(scenes, cli, tmp_path):
    out = tmp_path / "s.json"
    subprocess.run(
        [cli, "run", scenes / "predator.toml", "--duration", "3", "--seed", "5", "--quiet", "--summary-json", out],
        check=True,
    )
    want = json.loads(out.read_text())
    got = shoal.run(scenes / "predator.toml", duration=3, seed=5)
    assert got == want


def test_time_and_state_arrays(scenes):
    w = shoal.World.from_scene(scenes / "tank.toml", seed=3)
    n = w.slots
    w.step(60)
    assert w.steps == 60 and math.isclose(w.time, 1.0)
    assert w.velocities.shape == (n, 23, 3) and w.com.shape == (n, 3) and w.speed.shape == (n,)
    # Heading is a unit vector; speed is the norm of the centre of mass's velocity.
    assert np.allclose(np.linalg.norm(w.heading, axis=1), 1.0)
    assert np.allclose(np.linalg.norm(w.com_velocity, axis=1), w.speed)
    axes = w.axes
    assert np.allclose(axes @ axes.transpose(0, 2, 1), np.eye(3), atol=1e-9)
    # Arrays are copies: stepping does not change one already taken.
    before = w.nodes
    copy = before.copy()
    w.step(5)
    assert np.array_equal(before, copy) and not np.array_equal(w.nodes, copy)
    t = w.table()
    assert set(t) == {"id", "generation", "species", "sex", "alive", "intention", "behavior", "hunger", "libido", "fear"}
    assert all(len(v) == n for v in t.values())
    assert set(t["intention"]) <= set(shoal.INTENTIONS)
    assert set(t["sex"]) <= {"male", "female"}
    assert np.all((t["fear"] >= 0) & (t["fear"] <= 1))
    h = w.health()
    assert h["nonfinite_resets"] == 0 and h["energy_bound"]["muscle_work_j"] > 0
    assert 0 <= h["energy_bound"]["removed_fraction"] < 0.01


def test_same_seed_same_trajectory_for_any_thread_count(scenes):
    a = shoal.World.from_scene(scenes / "predator.toml", seed=11, threads=1)
    b = shoal.World.from_scene(scenes / "predator.toml", seed=11, threads=2)
    a.step(240)
    b.step(240)
    assert np.array_equal(a.nodes, b.nodes)
    c = shoal.World.from_scene(scenes / "predator.toml", seed=12)
    c.step(240)
    assert not np.array_equal(a.nodes, c.nodes)


def test_snapshot_and_restore_continue_bit_for_bit(scenes):
    w = shoal.World.from_scene(scenes / "school.toml")
    w.step(100)
    snap = w.snapshot()
    w.step(100)
    want = w.nodes
    w.restore(snap)
    assert w.steps == 100
    w.step(100)
    assert np.array_equal(w.nodes, want)
    # A snapshot of another world is refused, and the world is left as it was.
    other = shoal.World.from_scene(scenes / "tank.toml")
    with pytest.raises(shoal.ShoalError, match="does not fit"):
        other.restore(snap)
    with pytest.raises(shoal.ShoalError, match="not a Shoal snapshot"):
        w.restore(b"{not json")
    assert np.array_equal(w.nodes, want)


def test_events_since_the_last_call(scenes):
    w = shoal.World.from_scene(scenes / "school.toml")
    w.step(120)
    ev = w.events()
    assert ev, "16 prey change intention within 2 s"
    assert all(set(e) >= {"kind", "time", "step", "fish", "other"} for e in ev)
    changes = [e for e in ev if e["kind"] == "intention_changed"]
    assert changes and all(e["to"] in shoal.INTENTIONS for e in changes)
    assert all(0 < e["time"] <= w.time for e in ev)
    assert w.events() == []


def test_predators_eat_and_the_eaten_row_stays(scenes):
    w = shoal.World.from_scene(scenes / "predator.toml", seed=0)
    eaten = []
    for _ in range(40):
        w.step(300)
        eaten += [e for e in w.events() if e["kind"] == "prey_eaten"]
        if eaten:
            break
    assert eaten, "a predator catches a prey within 200 s"
    prey = eaten[0]["other"]
    assert not w.alive[prey] and prey not in w.ids
    assert w.nodes.shape[0] == w.slots
    with pytest.raises(shoal.ShoalError, match="not a live fish"):
        w.command(prey, swim=1.0)


def swimming_fish(scenes):
    """A school fish, commanded, after 5 s at the swim-MC's full speed."""
    w = shoal.World.from_scene(scenes / "school.toml")
    w.autonomous = False
    fish = w.ids[0]
    w.command(fish, swim=1.0)
    w.step(300)
    return w, fish


def yaw_after(w, fish, steps, **command):
    """Degrees the fish's heading turns (positive left) in `steps` steps after `command`."""
    h0 = w.heading[fish]
    w.command(fish, **command)
    w.step(steps)
    h1 = w.heading[fish]
    return math.degrees(math.atan2(h0[0] * h1[1] - h0[1] * h1[0], h0 @ h1))


def test_commands_go_through_the_motor_controllers(scenes):
    w, fish = swimming_fish(scenes)
    fast = w.speed[fish] / w.body_length[fish]
    assert fast > 0.5, f"swim-MC at full speed: {fast:.2f} BL/s"
    yaw = yaw_after(w, fish, 180, turn=90.0)
    assert 45 < yaw < 135, f"a 90° left turn turned {yaw:.0f}°"
    w.command(fish, swim=0.0, brake=1.0)
    w.step(300)
    assert w.speed[fish] / w.body_length[fish] < 0.5 * fast


def test_steering_turns_a_swimming_fish(scenes):
    # Steering while swimming (no turn-MC): a fish at full speed steered fully right for
    # 3 s turns right (measured on the predator: about 35 °/s) and keeps moving.
    w, fish = swimming_fish(scenes)
    yaw = yaw_after(w, fish, 180, steer=-1.0)
    assert -150 < yaw < -30, f"3 s of full right steering turned {yaw:.0f}°"
    assert w.speed[fish] / w.body_length[fish] > 0.2
    with pytest.raises(ValueError, match="steer"):
        w.command(fish, steer=1.5)


def test_direct_muscles_bend_the_body(scenes):
    w = shoal.World.from_scene(scenes / "school.toml")
    fish = w.ids[0]
    left = np.array([1.0 if side == "left" else 0.0 for _, side in shoal.MUSCLE_TABLE])
    assert left.sum() == 6
    w.set_muscles(fish, left)
    w.step(60)
    assert np.allclose(w.contractions[fish], left)
    n = w.nodes[fish]
    ax = w.axes[fish]
    tail = ax @ (n[-1] - w.com[fish])  # the last node (a caudal fin tip), in the body frame
    assert tail[1] > 0.1 * w.body_length[fish], f"tail swung {tail[1]:.3f} m to the left"
    w.release(fish)


def test_bad_input_raises_python_exceptions(scenes):
    w = shoal.World.from_scene(scenes / "school.toml")
    fish = w.ids[0]
    with pytest.raises(ValueError, match=r"shape \(12,\)"):
        w.set_muscles(fish, np.zeros(11))
    with pytest.raises(ValueError, match="shape"):
        w.set_muscles(fish, np.zeros((3, 4)))
    with pytest.raises(ValueError, match="finite"):
        w.set_muscles(fish, [math.nan] + [0.0] * 11)
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        w.set_muscles(fish, np.full(12, 1.5))
    with pytest.raises(ValueError, match="could not convert"):
        w.set_muscles(fish, np.array(["a"] * 12))
    with pytest.raises(ValueError, match="shape"):
        w.set_muscles_many([fish], np.zeros((2, 12)))
    with pytest.raises(shoal.ShoalError, match="not a live fish"):
        w.set_muscles(999, np.zeros(12))
    with pytest.raises(shoal.ShoalError, match="not a live fish"):
        w.release(-1)
    with pytest.raises(ValueError, match="swim"):
        w.command(fish, swim=math.nan)
    with pytest.raises(TypeError, match="needs one of"):
        w.command(fish)
    with pytest.raises(ValueError, match="left"):
        w.set_fins(fish, left=0.1)
    with pytest.raises(shoal.ShoalError, match="no species"):
        w.add_fish("shark", [1, 1, 1])
    # float32 and lists are accepted and converted.
    w.set_muscles(fish, np.zeros(12, dtype=np.float32))
    w.set_muscles(fish, [0.5] * 12)


def test_scene_errors_carry_every_diagnostic(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(
        'name = "x"\n[world]\nsize = [1.0, 1.0, -1.0]\nvisibility = 3.0\n[[population]]\nspecies = "a"\n'
        'count = 2\n[[species]]\nname = "a"\nbody_length = 99.0\n[species.mind]\nf0 = 0.05\n'
    )
    with pytest.raises(shoal.SceneError) as e:
        shoal.World.from_scene(bad)
    d = e.value.diagnostics
    assert [(x["line"], x["field"], x["kind"]) for x in d] == [
        (3, "world.size[2]", "out_of_range"),
        (5, "population[0].size", "inconsistent"),
        (10, "species[0].body_length", "out_of_range"),
        (12, "species[0].mind.f0", "out_of_range"),
    ]
    assert str(e.value).count("\n") == 3
    typo = tmp_path / "typo.toml"
    typo.write_text('name = "x"\n[world]\nvisibilty = 3.0\n')
    assert shoal.check(typo)[0]["suggestion"] == "visibility"
    assert all(set(x) >= {"file", "line", "column", "field", "kind", "message"} for x in d)
    assert all(x["file"].endswith("bad.toml") for x in d)
    assert shoal.check(bad) == d
    assert shoal.check('name = "ok"\n') == []
    with pytest.raises(FileNotFoundError):
        shoal.World.from_scene(tmp_path / "missing.toml")
    with pytest.raises(TypeError, match="path"):
        shoal.World.from_scene(42)
    with pytest.raises(shoal.SceneError):
        shoal.run('name = "x"\ndt = -1\n', duration=1)


def test_recordings_read_back_as_arrays(scenes, tmp_path):
    path = tmp_path / "school.shoal"
    w = shoal.World.from_scene(scenes / "school.toml")
    w.record(path)
    w.step(30)
    assert w.stop_recording() == 30
    r = shoal.read_recording(path)
    assert r["nodes"].shape == (30, 16, 23, 3) and r["nodes"].dtype == np.float32
    assert r["step"][-1] == 30 and math.isclose(r["time"][-1], w.time)
    assert r["header"]["seed"] == w.seed and r["header"]["species"][0]["name"] == "prey"
    # Positions are stored quantized (docs/recording.md: well under a millimetre).
    assert np.max(np.abs(r["nodes"][-1] - w.nodes)) < 1e-3
    assert r["alive"].all() and not r["truncated"]
    assert r["life"] is None  # a world without life
    # A file cut inside a frame reads up to the last whole frame.
    data = path.read_bytes()
    cut = tmp_path / "cut.shoal"
    cut.write_bytes(data[:-100])
    c = shoal.read_recording(cut)
    assert c["truncated"] and len(c["step"]) == 29
    # A damaged header is an error that names where it broke.
    bad = tmp_path / "bad.shoal"
    bad.write_bytes(b"not a recording at all")
    with pytest.raises(shoal.RecordingError, match="bad.shoal"):
        shoal.read_recording(bad)
    with pytest.raises(FileNotFoundError):
        shoal.read_recording(tmp_path / "none.shoal")


def test_a_recording_of_a_world_with_life_carries_its_ledger(scenes, tmp_path):
    path = tmp_path / "life.shoal"
    summary = shoal.run(scenes / "evolution.toml", duration=30, record=path)
    r = shoal.read_recording(path)
    assert r["life"] == summary["life"]
    ledger = r["life"]["ledger"]
    assert len(ledger) == 24 and all(f["lineage"]["parents"] is None for f in ledger)
    assert {"f0", "swim_gain"} <= set(ledger[0]["lineage"]["genome"])


def test_step_releases_the_gil(scenes):
    import threading
    import time

    w = shoal.World.from_scene(scenes / "school.toml")
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    start = time.perf_counter()
    w.step(600)
    end = time.perf_counter()
    stop.set()
    t.join()
    during = [x for x in ticks if start < x < end]
    # With the GIL held for the whole call the other thread would not tick at all.
    assert len(during) >= 5, f"{len(during)} ticks in {end - start:.2f} s"
