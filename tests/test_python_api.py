"""docs/python_api.md's examples run as they are, in order, in a fresh folder; and the API's own checks."""

import re
from pathlib import Path

import pytest

import qdp
from qdp.errors import ConfigError

PAGE = Path(__file__).resolve().parent.parent / "docs" / "python_api.md"


def examples() -> list[str]:
    return re.findall(r"```python\n(.*?)```", PAGE.read_text(), flags=re.S)


def test_the_pages_examples_run(tmp_path, monkeypatch):
    blocks = examples()
    assert len(blocks) >= 5
    monkeypatch.chdir(tmp_path)
    namespace = {}
    for number, block in enumerate(blocks, 1):
        try:
            exec(compile(block, f"{PAGE.name} example {number}", "exec"), namespace)
        except Exception as exc:
            raise AssertionError(f"docs/python_api.md example {number} fails: {type(exc).__name__}: {exc}") from exc
    assert set(namespace["study"].episodes["method"]) == {"qdp-hrl"}


def test_the_api_names_bad_input(tmp_path):
    with pytest.raises(ConfigError, match="unknown task"):
        qdp.train("pendulumm", out=tmp_path / "x")
    with pytest.raises(ConfigError, match="settings give 'seeds'"):
        qdp.train("pendulum", out=tmp_path / "x", settings={"seeds": (1,)})
    with pytest.raises(ConfigError, match="holds no completed run"):
        qdp.load_runs(tmp_path)
    (tmp_path / "r" / "seed0").mkdir(parents=True)
    (tmp_path / "r" / "seed0" / "episodes.csv").write_text("episode\n1\n")
    with pytest.raises(ConfigError, match="config.json is missing or not a run record"):
        qdp.load_runs(tmp_path / "r")
    with pytest.raises(ConfigError, match="episodes must be > 0"):
        qdp.evaluate("nowhere.pt", "pendulum", episodes=0)
