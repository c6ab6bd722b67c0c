"""Shared fixtures: the repository's aircraft files and the server binary."""

import os
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
FPS_PER_KT = 1.687809857101196  # 1852 / 3600 / 0.3048


@pytest.fixture(scope="session")
def root() -> pathlib.Path:
    return ROOT


@pytest.fixture(scope="session")
def maewing2() -> str:
    return str(ROOT / "studies" / "maewing2.toml")


@pytest.fixture(scope="session")
def aircraft(maewing2):
    import flexdyn

    return flexdyn.Aircraft.load(maewing2)


@pytest.fixture(scope="session")
def server_bin() -> str:
    """The `flexdyn` binary (FLEXDYN_BIN, else target/release/flexdyn: `cargo build --release`)."""
    path = os.environ.get("FLEXDYN_BIN", str(ROOT / "target" / "release" / "flexdyn"))
    assert os.access(path, os.X_OK), f"{path}: build it with `cargo build --release` (or set FLEXDYN_BIN)"
    return path


@pytest.fixture(autouse=True)
def _in_tmp(tmp_path, monkeypatch):
    """Run each test in its own folder: OpenMDAO writes `<problem>_out`
    folders into the working directory (paths here are absolute)."""
    monkeypatch.setenv("OPENMDAO_REPORTS", "0")
    monkeypatch.chdir(tmp_path)
