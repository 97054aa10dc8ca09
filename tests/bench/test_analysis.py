"""The analysis part's means of running another checkout: ``checkout_boot`` makes a process
and its children import that checkout's odobench."""

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
BOOT = ROOT / "scripts" / "bench" / "checkout_boot"


def test_a_process_started_with_the_boot_imports_the_checkouts_code(tmp_path):
    checkout = tmp_path / "checkout"
    subprocess.run(
        ["git", "-C", str(ROOT), "worktree", "add", "--detach", str(checkout), "HEAD"],
        check=True,
        capture_output=True,
    )
    try:
        env = {**os.environ, "ODOBENCH_CHECKOUT": str(checkout), "PYTHONPATH": str(BOOT)}
        code = (
            "import subprocess, sys, odobench.sim.world, odobench.estimator.noise\n"
            "print(odobench.sim.world.__file__, odobench.estimator.noise.__file__)\n"
            "child = 'import odobench.optimize.tuning.metrics as m; print(m.__file__)'\n"
            "subprocess.run([sys.executable, '-c', child], check=True)\n"
        )
        done = subprocess.run(
            [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
        )
        files = [Path(f) for f in done.stdout.split()]
        assert files == [
            checkout / "sim" / "world.py",
            checkout / "estimator" / "noise.py",
            checkout / "optimize" / "tuning" / "metrics.py",
        ]
        # without the boot the same code imports this checkout's
        env.pop("PYTHONPATH")
        mine = subprocess.run(
            [sys.executable, "-c", "import odobench.sim.world as w; print(w.__file__)"],
            env=env,
            capture_output=True,
            text=True,
            check=True,
        )
        assert Path(mine.stdout.strip()) == ROOT / "sim" / "world.py"
    finally:
        subprocess.run(
            ["git", "-C", str(ROOT), "worktree", "remove", "--force", str(checkout)],
            capture_output=True,
        )
