"""The randomized scenario generator (shoal.scenarios) and a modest count of its scenarios
run headless; the full study is python/examples/generalize.py (docs/generalization.md)."""

import tomllib

import pytest

import shoal
from shoal.scenarios import BEHAVIORS, generate


@pytest.mark.parametrize("behavior", BEHAVIORS)
def test_scenarios_are_valid_repeatable_and_span_the_ranges(behavior):
    drawn = generate(behavior, 40)
    assert [s.toml for s in drawn] == [s.toml for s in generate(behavior, 40)]
    assert [s.toml for s in generate(behavior, 5)] == [s.toml for s in drawn[:5]]
    assert drawn[0].toml != generate(behavior, 1, master_seed=7)[0].toml
    for s in drawn:
        assert shoal.check(s.toml) == [], s.name
    lengths = [s.params["body_length"] for s in drawn]
    currents = [s.params["current_bl_s"] for s in drawn]
    assert min(lengths) >= 0.05 and max(lengths) <= 1.5
    assert min(lengths) < 0.1 and max(lengths) > 0.7, "log-uniform over 0.05–1.5 m reaches both ends"
    assert 0 <= min(currents) and max(currents) <= 0.3 and max(currents) > 0.2
    # 0–5 rocks are drawn and placed where they fit clear of the start region (the hook's
    # small tank takes at most 3 or 4).
    rocks = {s.params["rocks"] for s in drawn}
    assert 0 in rocks and max(rocks) >= 3
    if behavior == "school":
        counts = [s.params["fish"] for s in drawn]
        assert min(counts) >= 8 and max(counts) <= 64 and max(counts) - min(counts) > 30
        t = tomllib.loads(drawn[0].toml)
        assert t["species"][0]["body_length"] == pytest.approx(lengths[0])


@pytest.mark.parametrize("behavior, at_least", [("hook", 5), ("predation", 5)])
def test_unseen_scenarios_hold(behavior, at_least):
    # The behaviors hold on the full study (docs/generalization.md, master seed 1994: the
    # hook 39 of 40, predation 39 of 40) and on its first six scenarios: measured 6 and 6 of 6
    # (at 39 of 40, five or more of six pass in 99 % of samples).
    drawn = generate(behavior, 6)
    passed = [s.check(shoal.run(s.toml, duration=s.duration)) for s in drawn]
    assert sum(passed) >= at_least, f"{behavior}: {passed}"
