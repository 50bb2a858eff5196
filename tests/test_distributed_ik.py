"""``examples/distributed_ik.py`` over two processes gives the one-process answer."""

import subprocess
import sys
from pathlib import Path

import numpy as np

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "distributed_ik.py"


def _run(processes: int, out: Path) -> str:
    result = subprocess.run(
        [
            sys.executable,
            str(EXAMPLE),
            "--processes",
            str(processes),
            "--targets",
            "128",
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
        timeout=900,
        check=False,
    )
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    return result.stdout


def test_two_processes_solve_their_shards_and_gather_the_one_process_answer(
    tmp_path: Path,
) -> None:
    two = _run(2, tmp_path / "two.npz")
    one = _run(1, tmp_path / "one.npz")
    assert "process 0/2: solved [64] of 128" in two
    assert "process 1/2: solved [64] of 128" in two
    assert "process 0/1: solved [128] of 128" in one
    a, b = np.load(tmp_path / "two.npz"), np.load(tmp_path / "one.npz")
    assert a["q"].shape == b["q"].shape == (128, 6)
    same = a["converged"] == b["converged"]
    assert same.mean() >= 0.99
    both = a["converged"] & b["converged"]
    assert both.sum() >= 0.8 * 128
    np.testing.assert_allclose(a["q"][both], b["q"][both], atol=1e-4)
