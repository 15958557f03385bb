# SPDX-License-Identifier: Apache-2.0
"""Shared fixtures of the irnuc Python tests: the built extension (or a clean skip), the CLI,
and a tiny simulated sequence."""

import os
import pathlib

import numpy as np
import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


def _find_cli():
    env = os.environ.get("IRNUC_CLI")
    if env:  # relative to where pytest was started; the tests run the CLI in other folders
        return os.path.abspath(env)
    for d in ("build", "build-py"):
        p = REPO / d / "tools" / "irnuc" / "irnuc"
        if p.exists():
            return str(p)
    return None


@pytest.fixture(scope="session")
def cli():
    """Path of the irnuc command-line tool ($IRNUC_CLI, else build/tools/irnuc/irnuc)."""
    p = _find_cli()
    if not p or not os.access(p, os.X_OK):
        pytest.fail(f"the irnuc CLI was not found (IRNUC_CLI={os.environ.get('IRNUC_CLI')!r}); "
                    "build the irnuc_cli target or set IRNUC_CLI")
    return p


@pytest.fixture(scope="session")
def seq():
    """(raw uint16, truth float32) of 40 frames 32x24 from the simulator, seed 3."""
    import irnuc

    raw, truth = irnuc.simulate(frames=40, size=(32, 24), seed=3)
    raw.setflags(write=False)
    truth.setflags(write=False)
    return raw, truth


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
