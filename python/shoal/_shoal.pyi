"""Type stubs of the native module (``python/src/lib.rs``)."""

import os
from typing import Any, Literal, Sequence, TypedDict

import numpy as np
import numpy.typing as npt

NODES: int
MUSCLES: int
MUSCLE_TABLE: list[tuple[int, Literal["left", "right"]]]
INTENTIONS: list[str]
BEHAVIORS: list[str]
VERSION: str

Scene = str | os.PathLike[str]
F64 = npt.NDArray[np.float64]

class Diagnostic(TypedDict):
    file: str
    line: int
    column: int
    field: str
    kind: str
    message: str
    expected: str
    found: str | None
    suggestion: str | None

class Event(TypedDict, total=False):
    kind: str
    time: float
    step: int
    fish: int
    other: int | None
    # intention_changed
    to: str
    # courtship_stage
    stage: str

class ShoalError(Exception):
    """Something Shoal was asked could not be done."""

class SceneError(ShoalError):
    """An invalid scene; ``diagnostics`` lists every problem ``shoal check`` reports."""

    diagnostics: list[Diagnostic]

class RecordingError(ShoalError):
    """A recording that cannot be written or read; the message says where it broke."""

class World:
    """A simulated world of one scene. Arrays are indexed by fish slot and are copies."""

    @staticmethod
    def from_scene(source: Scene, seed: int | None = None, threads: int = 1) -> World:
        """The world of a scene file (path) or TOML text; ``seed`` replaces the scene's."""
    @staticmethod
    def default(seed: int | None = None, threads: int = 1) -> World:
        """The built-in default scene."""
    def step(self, n: int = 1) -> None:
        """Advances ``n`` steps with the GIL released; Ctrl-C interrupts between steps."""
    @property
    def time(self) -> float: ...
    @property
    def dt(self) -> float: ...
    @property
    def steps(self) -> int: ...
    @property
    def seed(self) -> int: ...
    @property
    def threads(self) -> int: ...
    @property
    def slots(self) -> int:
        """Rows of every per-fish array."""
    @property
    def ids(self) -> list[int]:
        """Slots of the live fishes."""
    @property
    def species(self) -> list[str]: ...
    @property
    def scene(self) -> str:
        """The resolved scene, TOML."""
    @property
    def nodes(self) -> F64:
        """(slots, 23, 3) node positions, metres."""
    @property
    def velocities(self) -> F64:
        """(slots, 23, 3) node velocities, m/s."""
    @property
    def contractions(self) -> F64:
        """(slots, 12) muscle contractions in [0, 1]."""
    @property
    def com(self) -> F64:
        """(slots, 3) centres of mass, metres."""
    @property
    def heading(self) -> F64:
        """(slots, 3) unit forward axes."""
    @property
    def axes(self) -> F64:
        """(slots, 3, 3): rows forward, left, up of each body frame."""
    @property
    def com_velocity(self) -> F64:
        """(slots, 3) velocities of the centres of mass, m/s."""
    @property
    def speed(self) -> F64:
        """(slots,) speeds of the centres of mass, m/s."""
    @property
    def body_length(self) -> F64:
        """(slots,) body lengths, metres."""
    @property
    def alive(self) -> npt.NDArray[np.bool_]:
        """(slots,) which slots hold a live fish."""
    autonomous: bool
    def bodies(self, fish: Sequence[int] | None = None) -> tuple[F64, F64, F64, F64, F64]:
        """(nodes, velocities, com, com_velocity, axes) of ``fish`` in one pass."""
    def swim_observations(
        self, fish: Sequence[int], targets: npt.ArrayLike
    ) -> tuple[npt.NDArray[np.float32], F64, npt.NDArray[np.bool_]]:
        """The swimming environments' observations (k, 145), distances (k,) and finiteness."""
    def table(self) -> dict[str, np.ndarray]:
        """id, generation, species, sex, alive, intention, behavior, hunger, libido, fear."""
    def events(self) -> list[Event]:
        """The events since the last call, oldest first."""
    def command(
        self,
        fish: int,
        *,
        swim: float | None = None,
        turn: float | None = None,
        pitch: float | None = None,
        brake: float | None = None,
        mouth: bool | None = None,
    ) -> None:
        """Steers a fish through its motor controllers; its mind leaves it until release."""
    def set_muscles(self, fish: int, contractions: npt.ArrayLike) -> None:
        """Twelve contractions in [0, 1], held until changed or released."""
    def set_muscles_many(self, fish: Sequence[int], contractions: npt.ArrayLike) -> None:
        """``set_muscles`` for k fishes: contractions (k, 12)."""
    def set_controls(self, fish: Sequence[int], contractions: npt.ArrayLike, fins: npt.ArrayLike) -> None:
        """Muscles (k, 12) and fin angles (k, 2) of k fishes in one call."""
    def set_fins(self, fish: int, left: float = ..., right: float = ..., yaw: float = 0.0, brake: float = 0.0) -> None:
        """Pectoral fin angles γ in [π/4, π] (π/2 neutral), yaw in [−1, 1], brake in [0, 1]."""
    def release(self, fish: int) -> None:
        """Gives a fish back to its motor controllers and mind."""
    def add_fish(self, species: str | int, position: Sequence[float], heading: Sequence[float] = ...) -> int:
        """Adds a fish at rest; returns its id."""
    def remove_fish(self, fish: int) -> None: ...
    def set_physics_only(self, on: bool) -> None:
        """Runs the bodies alone (no environment, senses, minds or contacts)."""
    def health(self) -> dict[str, Any]:
        """nonfinite_resets, obstacle_penetrations, fish_interpenetrations, rock_contacts, energy_bound."""
    def snapshot(self) -> bytes:
        """The state as bytes (the snapshot format ``shoal resume`` reads)."""
    def restore(self, data: bytes) -> None:
        """Puts back a snapshot of this world's scene."""
    def record(self, path: str | os.PathLike[str], every: int = 1) -> None:
        """Starts recording a ``.shoal`` file."""
    def stop_recording(self) -> int:
        """Finishes the recording; returns the frames written."""

def run(
    scene: Scene,
    duration: float | None = None,
    steps: int | None = None,
    seed: int | None = None,
    threads: int = 1,
    record: str | os.PathLike[str] | None = None,
) -> dict[str, Any]:
    """Runs a scene headless as ``shoal run``; returns its summary."""

def check(scene: Scene) -> list[Diagnostic]:
    """A scene's diagnostics (empty when valid)."""

def read_recording(path: str | os.PathLike[str]) -> dict[str, Any]:
    """A ``.shoal`` recording as arrays (header, step, time, nodes, alive, …, events), and
    ``life``: in a world with life, the life its frames carry (the run summary's ``life``:
    counts, census, the ledger of every fish with its lineage and genome), else None."""
