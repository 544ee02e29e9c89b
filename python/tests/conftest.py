from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def scenes() -> Path:
    return ROOT / "scenes"


@pytest.fixture
def cli() -> Path:
    """The `shoal` binary (`make build`), for comparing with the command line."""
    p = ROOT / "target" / "release" / "shoal"
    if not p.exists():
        pytest.skip("target/release/shoal is not built (make build)")
    return p
