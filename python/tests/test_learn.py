"""Learning to swim (python/examples/learn_swim.py) with a small budget."""

import importlib.util
from pathlib import Path

import numpy as np

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "learn_swim.py"


def load():
    spec = importlib.util.spec_from_file_location("learn_swim", EXAMPLE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_learning_improves_the_speed(tmp_path):
    ls = load()
    best_x, best_v, curve = ls.learn(generations=25, popsize=10, seed=1, settle=1.0, measure=2.0, threads=1)
    first = curve[0]["best"]
    assert best_v > 1.3 * first, f"learned {best_v:.3f} BL/s from a first generation's best of {first:.3f}"
    assert np.mean([c["mean"] for c in curve[-5:]]) > curve[0]["mean"]
    # The saved gait plays back at the speed it was learned at (the same trial, longer).
    gait = ls.gait_json(best_x, best_v)
    v = ls.play(gait, str(tmp_path / "g.shoal"), 3.0)
    assert v > 0.5 * best_v
    assert (tmp_path / "g.shoal").stat().st_size > 0
