"""Shared fixtures. The tests run against the installed package (pip install .)."""

from __future__ import annotations

import os

import pytest

import lammps_susp
from lammps_susp import environment


def pytest_addoption(parser):
    parser.addoption(
        "--slow",
        action="store_true",
        help="also run the tests marked slow (minutes to an hour each, not in CI)",
    )


def pytest_collection_modifyitems(config, items):
    if config.getoption("--slow"):
        return
    skip = pytest.mark.skip(reason="slow: run with pytest --slow")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)


def pytest_configure(config):
    if not environment.plugin_available():
        raise pytest.UsageError(
            f"lammps-susp plugin missing at {environment.PLUGIN_FILE}: install the "
            "package with 'pip install .' before running the tests"
        )


@pytest.fixture
def new_lammps():
    """Factory of LAMMPS instances (quiet), all closed at the end of the test."""
    from lammps import lammps

    made = []

    def make():
        lmp = lammps(cmdargs=["-nocite", "-log", "none", "-screen", "none"])
        made.append(lmp)
        return lmp

    yield make
    for lmp in made:
        lmp.close()


@pytest.fixture
def clean_env():
    """Environment for child processes without our MPI/plugin preparation."""
    env = dict(os.environ)
    env.pop("LAMMPS_PLUGIN_PATH", None)
    env.pop("LD_LIBRARY_PATH", None)
    return env


__all__ = ["lammps_susp"]
