"""The sharded-batch tests, in a process whose JAX sees 4 forced host devices."""

import os
import subprocess
import sys
from pathlib import Path

TESTS = Path(__file__).resolve().parent


def test_sharded_batches_in_a_four_device_process() -> None:
    env = dict(
        os.environ,
        GEOSEM_SHARDED_TESTS="1",
        XLA_FLAGS="--xla_force_host_platform_device_count=4",
        JAX_PLATFORMS="cpu",
    )
    result = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", str(TESTS / "sharded")],
        capture_output=True,
        text=True,
        timeout=900,
        env=env,
        check=False,
        cwd=TESTS.parent,
    )
    assert result.returncode == 0, result.stdout[-6000:] + result.stderr[-2000:]
    assert " passed" in result.stdout and "failed" not in result.stdout
