"""Scene variants: a scene with some of its fields replaced, for sweeps and scripts."""

from __future__ import annotations

import os
import tomllib
from pathlib import Path
from typing import Any, Mapping

import tomli_w

# The built-in species a scene may name without defining them (docs/scenes.md).
_BUILTIN_SPECIES = ("default", "prey", "predator")
# How an entry of an array of tables is named in a path, besides its index.
_NAME_KEYS = {"species": "name", "population": "species"}


def scene_text(scene: str | os.PathLike[str]) -> str:
    """The TOML text of a scene given as a path or as the text itself (a str with a
    newline or an ``=`` is text, as ``World.from_scene`` reads it)."""
    if isinstance(scene, str) and ("\n" in scene or "=" in scene):
        return scene
    return Path(scene).read_text(encoding="utf-8")


def _step(node: Any, key: str, path: str, create: bool) -> Any:
    if isinstance(node, dict):
        if key not in node:
            if not create:
                raise KeyError(path)
            node[key] = {}
        return node[key]
    raise KeyError(path)


def _entry(table: dict, name: str, seg: str, path: str) -> dict:
    """The entry ``seg`` (an index or a name) of the array of tables ``name``, added (for a
    built-in species, inheriting it) when a species is named that the scene lacks."""
    entries = table.setdefault(name, [])
    if not isinstance(entries, list):
        raise ValueError(f"{path}: `{name}` is not an array of tables in this scene")
    if seg.isdigit():
        i = int(seg)
        if i >= len(entries):
            raise ValueError(f"{path}: the scene has {len(entries)} `{name}` entries, not {i + 1}")
        return entries[i]
    key = _NAME_KEYS.get(name)
    if key is None:
        raise ValueError(f"{path}: `{name}` entries are named by index (e.g. `{name}.0`)")
    for e in entries:
        if e.get(key) == seg:
            return e
    if name == "species" and seg in _BUILTIN_SPECIES:
        entry = {"name": seg, "inherits": seg}
        entries.append(entry)
        return entry
    known = [e.get(key) for e in entries]
    raise ValueError(f"{path}: no `{name}` entry with {key} = {seg!r} (the scene has {known})")


def scene_with(scene: str | os.PathLike[str], overrides: Mapping[str, Any]) -> str:
    """The TOML text of ``scene`` with the fields of ``overrides`` replaced.

    A key is a dotted path as ``docs/scenes.md`` names fields: ``world.visibility``,
    ``seed``. An array of tables is entered by index (``population.0.count``) or by name:
    a species by its ``name`` (``species.prey.mind.f0``; a built-in species the scene does
    not define is added, inheriting the built-in), a population by its ``species``
    (``population.prey.count``). The result is checked when it is loaded.
    """
    doc = tomllib.loads(scene_text(scene))
    for path, value in overrides.items():
        segs = path.split(".")
        node: Any = doc
        i = 0
        while i < len(segs) - 1:
            seg = segs[i]
            if seg in ("species", "population", "rock", "plant") and node is doc:
                node = _entry(doc, seg, segs[i + 1], path)
                i += 2
                continue
            node = _step(node, seg, path, create=True)
            i += 1
        if i != len(segs) - 1 or not isinstance(node, dict):
            raise ValueError(f"{path}: names a table, not a field")
        if isinstance(value, tuple):
            value = list(value)
        if hasattr(value, "item"):  # numpy scalars
            value = value.item()
        node[segs[-1]] = value
    return tomli_w.dumps(doc)
