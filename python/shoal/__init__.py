"""Shoal: artificial fishes after Tu & Terzopoulos, "Artificial Fishes: Physics, Locomotion,
Perception, Behavior" (SIGGRAPH 1994), from Python.

Each fish is a 23-node, 91-spring body with 12 muscle springs that swims only by contracting
its muscles against simulated water; its mind (habits, hunger, libido, fear, intentions,
behavior routines) steers it through motor controllers.

- :class:`World` — a world of one scene: step it (the GIL released), read its state as numpy
  arrays, steer fishes, snapshot and restore, record.
- :func:`run` — a scene run headless, as ``shoal run``: its summary as a dict.
- :func:`check` — a scene's diagnostics, as ``shoal check``.
- :func:`read_recording` — a ``.shoal`` recording as arrays.
- :func:`sweep` — runs over a grid of scene parameters and seeds, each in its own process,
  locally or on Ray.
- :mod:`shoal.scenarios` — randomized scenarios for judging behaviors on unseen scenes.
- :mod:`shoal.envs` — Gymnasium environments for learning to swim (``shoal/Swim-v0``,
  ``shoal/SwimToTarget-v0``).

Errors: :class:`ShoalError`, and its subclasses :class:`SceneError` (with ``diagnostics``) and
:class:`RecordingError`; wrong shapes and values raise ``ValueError``, wrong types ``TypeError``.
"""

from shoal._shoal import (
    BEHAVIORS,
    INTENTIONS,
    MUSCLE_TABLE,
    MUSCLES,
    NODES,
    VERSION,
    RecordingError,
    SceneError,
    ShoalError,
    World,
    check,
    read_recording,
    run,
)
from shoal import scenarios
from shoal.metrics import polarization, nearest_neighbour_bl
from shoal.scenes import scene_with
from shoal.sweep import sweep

__version__ = VERSION

__all__ = [
    "BEHAVIORS",
    "INTENTIONS",
    "MUSCLE_TABLE",
    "MUSCLES",
    "NODES",
    "RecordingError",
    "SceneError",
    "ShoalError",
    "World",
    "check",
    "nearest_neighbour_bl",
    "polarization",
    "read_recording",
    "run",
    "scenarios",
    "scene_with",
    "sweep",
]


def _register_envs() -> None:
    # Registered on import so that ``gymnasium.make("shoal/Swim-v0")`` works after
    # ``import shoal`` (Gymnasium also imports the module named before the slash).
    try:
        import gymnasium
    except ImportError:  # gymnasium is a dependency; tolerate its absence for plain use
        return
    for name, entry in (
        ("shoal/Swim-v0", "shoal.envs:SwimEnv"),
        ("shoal/SwimToTarget-v0", "shoal.envs:SwimToTargetEnv"),
    ):
        if name not in gymnasium.registry:
            gymnasium.register(
                id=name,
                entry_point=entry,
                vector_entry_point=entry.replace("Env", "VectorEnv"),
                max_episode_steps=300,
            )


_register_envs()
