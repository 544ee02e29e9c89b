"""Sweeps: a scene run over every combination of a grid of parameters and seeds, each run in
a process of its own, on this machine's cores (``backend="local"``) or on a Ray cluster
(``backend="ray"``)."""

from __future__ import annotations

import itertools
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from multiprocessing import get_context
from typing import Any, Callable, Iterable, Mapping, Sequence

from shoal.scenes import scene_text, scene_with

DEFAULT_METRICS = (
    "school.polarization_mean",
    "school.nn_distance_bl_mean",
    "events.prey_eaten",
    "events.matings",
    "events.hooked",
    "health.nonfinite_resets",
)


def _pick(summary: Mapping[str, Any], path: str) -> Any:
    node: Any = summary
    for seg in path.split("."):
        if not isinstance(node, Mapping) or seg not in node:
            raise KeyError(f"the run summary has no `{path}`")
        node = node[seg]
    return node


def _run_one(text: str, params: dict, seed: int, duration: float, metrics: Sequence[str]) -> dict:
    # Imported here: this runs in a fresh worker process.
    from shoal._shoal import run

    start = time.perf_counter()
    summary = run(text, duration=duration, seed=seed)
    row = dict(params)
    row["seed"] = seed
    for m in metrics:
        row[m] = _pick(summary, m)
    row["trajectory_hash"] = summary["trajectory_hash"]
    row["wall_s"] = time.perf_counter() - start
    return row


def _combinations(grid: Mapping[str, Iterable[Any]]) -> list[dict]:
    keys = list(grid)
    values = [list(grid[k]) for k in keys]
    for k, v in zip(keys, values):
        if not v:
            raise ValueError(f"grid[{k!r}] is empty")
    return [dict(zip(keys, combo)) for combo in itertools.product(*values)]


def sweep(
    scene: str | os.PathLike[str],
    grid: Mapping[str, Iterable[Any]] | None = None,
    seeds: Iterable[int] = (0,),
    duration: float = 60.0,
    metrics: Sequence[str] = DEFAULT_METRICS,
    backend: str = "local",
    workers: int | None = None,
    ray_address: str | None = None,
    progress: bool | Callable[[int, int, dict], None] = True,
) -> list[dict]:
    """Runs ``scene`` for every combination of ``grid`` (scene field paths, as
    :func:`shoal.scene_with` reads them, to lists of values) and every seed, ``duration``
    simulated seconds each, and returns one row per run, in grid-then-seed order: the
    parameters, ``seed``, each of ``metrics`` (dotted paths into the run summary, e.g.
    ``"school.polarization_mean"``), ``trajectory_hash`` and ``wall_s``.

    Every variant is checked before any run starts: a bad value raises :class:`SceneError`
    naming the field. ``backend="local"`` runs each in a process of its own (the standard
    library's process pool, ``workers`` at a time, the CPU count by default);
    ``backend="ray"`` runs each as a Ray task, connecting to ``ray_address`` (or starting a
    local cluster when Ray is not yet initialized). ``progress`` prints a line per finished
    run to stderr (or is a callable ``(done, total, row)``).
    """
    from shoal._shoal import check, SceneError

    grid = dict(grid or {})
    seeds = [int(s) for s in seeds]
    if not seeds:
        raise ValueError("seeds is empty")
    if not (duration >= 0 and duration < float("inf")):
        raise ValueError(f"duration must be finite and ≥ 0, got {duration}")
    if backend not in ("local", "ray"):
        raise ValueError(f"backend must be 'local' or 'ray', got {backend!r}")
    base = scene_text(scene)
    combos = _combinations(grid) if grid else [{}]
    texts = []
    for params in combos:
        text = scene_with(base, params) if params else base
        problems = check(text)
        if problems:
            err = SceneError(f"the variant {params} is invalid:\n" + "\n".join(p["message"] for p in problems))
            err.diagnostics = problems
            raise err
        texts.append(text)
    jobs = [(text, params, seed) for text, params in zip(texts, combos) for seed in seeds]
    report = _reporter(progress, len(jobs))
    if backend == "local":
        rows = _local(jobs, duration, list(metrics), workers, report)
    else:
        rows = _ray(jobs, duration, list(metrics), ray_address, workers, report)
    return rows


def _reporter(progress, total: int) -> Callable[[int, dict], None]:
    if callable(progress):
        return lambda done, row: progress(done, total, row)
    if not progress:
        return lambda done, row: None

    def line(done: int, row: dict) -> None:
        shown = {k: v for k, v in row.items() if k not in ("trajectory_hash",)}
        print(f"sweep: {done}/{total} {shown}", file=sys.stderr, flush=True)

    return line


def _local(jobs, duration, metrics, workers, report) -> list[dict]:
    rows: list[dict | None] = [None] * len(jobs)
    # A fresh process per run ("spawn", one task per child): no run shares memory or
    # threads with another or with the caller.
    ctx = get_context("spawn")
    with ProcessPoolExecutor(max_workers=workers or os.cpu_count() or 1, mp_context=ctx, max_tasks_per_child=1) as pool:
        futures = {pool.submit(_run_one, text, params, seed, duration, metrics): i for i, (text, params, seed) in enumerate(jobs)}
        for done, fut in enumerate(as_completed(futures), 1):
            i = futures[fut]
            rows[i] = fut.result()
            report(done, rows[i])
    return rows  # type: ignore[return-value]


def _ray(jobs, duration, metrics, address, workers, report) -> list[dict]:
    try:
        import ray
    except ImportError as e:
        raise ImportError("backend='ray' needs Ray: pip install 'shoal[ray]' (or ./python[ray])") from e
    if not ray.is_initialized():
        kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False}
        if address is not None:
            kwargs["address"] = address
        elif workers is not None:
            kwargs["num_cpus"] = workers
        ray.init(**kwargs)
    task = ray.remote(num_cpus=1)(_run_one)
    refs = [task.remote(text, params, seed, duration, metrics) for text, params, seed in jobs]
    index = {ref: i for i, ref in enumerate(refs)}
    rows: list[dict | None] = [None] * len(jobs)
    pending = list(refs)
    done = 0
    while pending:
        ready, pending = ray.wait(pending, num_returns=1)
        for ref in ready:
            i = index[ref]
            rows[i] = ray.get(ref)
            done += 1
            report(done, rows[i])
    return rows  # type: ignore[return-value]
