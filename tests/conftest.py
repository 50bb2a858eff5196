"""Fixtures shared by the whole test suite: dtypes with their x64 mode, tolerances, seeds."""

import os
import zlib
from collections.abc import Iterator

import jax
import numpy as np
import pytest
from _tolerances import Tolerance, tolerance

pytest_plugins = ("lie_cases",)  # the Lie-group suite's fixtures (group, regime, xi, ...)
# The sharded tests need JAX started with several devices: tests/test_sharding.py runs them
# in a process of their own.
collect_ignore = [] if os.environ.get("GEOSEM_SHARDED_TESTS") else ["sharded"]

DTYPES = (np.dtype(np.float32), np.dtype(np.float64))


@pytest.fixture
def x64() -> Iterator[None]:
    """Run the test with ``jax_enable_x64`` on; the previous setting is restored afterwards."""
    with jax.enable_x64(True):
        yield


@pytest.fixture(params=DTYPES, ids=lambda d: d.name)
def dtype(request: pytest.FixtureRequest) -> Iterator[np.dtype]:
    """Each floating dtype, float64 with x64 on and float32 with it off (JAX's default)."""
    with jax.enable_x64(request.param == np.float64):
        yield request.param


@pytest.fixture
def tol(dtype: np.dtype) -> Tolerance:
    """The tolerances of the test's ``dtype`` (see ``_tolerances.TOL``)."""
    return tolerance(dtype)


@pytest.fixture
def seed(request: pytest.FixtureRequest) -> int:
    """A seed fixed by the test's id: reproducible, and different for each parametrisation."""
    return zlib.crc32(request.node.nodeid.encode())


@pytest.fixture
def rng(seed: int) -> np.random.Generator:
    """A seeded NumPy generator."""
    return np.random.default_rng(seed)


@pytest.fixture
def key(seed: int) -> jax.Array:
    """A seeded JAX key."""
    return jax.random.key(seed)
