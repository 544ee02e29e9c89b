"""Sweeps on the process pool and on Ray, and the scene variants they run."""

import tomllib

import pytest

import shoal

SCENE = """
name = "mini"
dt = 0.016666666666666666
seed = 1
[world]
size = [8.0, 6.0, 4.0]
[[population]]
species = "prey"
count = 4
region = { min = [2.0, 2.0, 1.5], max = [3.0, 3.0, 2.5] }
"""


def test_scene_with_replaces_fields_by_path():
    t = tomllib.loads(shoal.scene_with(SCENE, {"population.0.count": 6, "species.prey.mind.f0": 0.4, "world.visibility": 5.0}))
    assert t["population"][0]["count"] == 6
    assert t["species"] == [{"name": "prey", "inherits": "prey", "mind": {"f0": 0.4}}]
    assert t["world"]["visibility"] == 5.0
    t = tomllib.loads(shoal.scene_with(SCENE, {"population.prey.count": 9}))
    assert t["population"][0]["count"] == 9
    with pytest.raises(ValueError, match="not 3"):
        shoal.scene_with(SCENE, {"population.2.count": 1})
    with pytest.raises(ValueError, match="no `population` entry"):
        shoal.scene_with(SCENE, {"population.shark.count": 1})


def test_local_sweep_rows_repeat_the_single_runs():
    rows = shoal.sweep(SCENE, grid={"population.0.count": [3, 5]}, seeds=[0, 1], duration=1.0, workers=2, progress=False)
    assert [(r["population.0.count"], r["seed"]) for r in rows] == [(3, 0), (3, 1), (5, 0), (5, 1)]
    for r in rows:
        alone = shoal.run(shoal.scene_with(SCENE, {"population.0.count": r["population.0.count"]}), duration=1.0, seed=r["seed"])
        assert r["trajectory_hash"] == alone["trajectory_hash"]
        assert r["school.polarization_mean"] == alone["school"]["polarization_mean"]
    assert rows[0]["trajectory_hash"] != rows[1]["trajectory_hash"]


def test_a_bad_variant_is_refused_before_any_run():
    with pytest.raises(shoal.SceneError) as e:
        shoal.sweep(SCENE, grid={"species.prey.mind.f0": [0.3, 0.9]}, seeds=[0], duration=1.0, progress=False)
    assert e.value.diagnostics[0]["field"].endswith("mind.f0")
    with pytest.raises(ValueError, match="backend"):
        shoal.sweep(SCENE, seeds=[0], duration=1.0, backend="spark")


def test_ray_sweep_matches_local():
    ray = pytest.importorskip("ray")
    grid = {"population.0.count": [3, 4]}
    local = shoal.sweep(SCENE, grid=grid, seeds=[2], duration=1.0, workers=2, progress=False)
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        remote = shoal.sweep(SCENE, grid=grid, seeds=[2], duration=1.0, backend="ray", progress=False)
    finally:
        ray.shutdown()
    strip = lambda rows: [{k: v for k, v in r.items() if k != "wall_s"} for r in rows]  # noqa: E731
    assert strip(remote) == strip(local)
