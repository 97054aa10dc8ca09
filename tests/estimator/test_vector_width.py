"""512-bit vectors (odobench.estimator.compile_settings): set only where they exist and nobody
chose otherwise, and the same bits as 256-bit code, for the kernel's transcendentals (default
suite) and for the UKF itself (slow: two cold kernel compiles)."""

import json
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from odobench.estimator import compile_settings
from odobench.estimator.compile_settings import NARROW, WIDE, prefer_wide_vectors, wide_features


def host_features() -> dict[str, bool]:
    import llvmlite.binding as llvm

    return dict(llvm.get_host_cpu_features())


needs_avx512 = pytest.mark.skipif(
    not host_features().get("avx512f"), reason="the host has no AVX-512F"
)


def test_wide_features_flatten_the_host_map_and_turn_off_the_256_bit_preference():
    host = {"sse2": True, "avx512f": True, "amx-tile": False}
    assert wide_features(host) == "-amx-tile,+avx512f,+sse2,-prefer-256-bit"
    assert wide_features({"avx2": True, "avx512f": False}) is None
    assert wide_features({}) is None


def test_the_users_features_and_a_disabled_avx_are_kept(monkeypatch):
    monkeypatch.setenv("NUMBA_CPU_FEATURES", "+sse2")
    assert prefer_wide_vectors() is None
    assert os.environ["NUMBA_CPU_FEATURES"] == "+sse2"
    monkeypatch.delenv("NUMBA_CPU_FEATURES")
    monkeypatch.setenv("NUMBA_ENABLE_AVX", "0")
    assert prefer_wide_vectors() is None
    assert "NUMBA_CPU_FEATURES" not in os.environ


@needs_avx512
def test_importing_the_kernel_tells_numba_to_prefer_512_bit_vectors():
    import numba

    import odobench.estimator.ukf  # noqa: F401

    assert numba.config.CPU_FEATURES.endswith(WIDE)
    assert os.environ["NUMBA_CPU_FEATURES"] == numba.config.CPU_FEATURES


# A loop over lanes through the kernel's transcendentals, compiled in a fresh process with the
# features given; prints whether 512-bit registers appear and writes the results.
TRANSCENDENTALS = textwrap.dedent(
    """
    import json, sys
    import numba, numpy as np
    from odobench.estimator.fastmath import atan2, atan_quotient, sincos

    @numba.njit(fastmath={"contract"}, error_model="numpy")
    def lanes(x, y, out):
        for i in range(x.size):
            s, c = sincos(x[i])
            head, t, num, den = atan_quotient(abs(x[i]), abs(y[i]))
            out[0, i] = s
            out[1, i] = c
            out[2, i] = atan2(y[i], x[i])
            out[3, i] = head + (t * (num / den) + t)

    rng = np.random.default_rng(7)
    x = np.concatenate([rng.normal(0, 3, 4096), 10.0 ** rng.uniform(-12, 5, 4096)])
    y = np.concatenate([rng.normal(0, 3, 4096), -(10.0 ** rng.uniform(-12, 5, 4096))])
    x[:4], y[:4] = [0.0, -0.0, 1e-300, np.pi / 2], [0.0, 1.0, 0.0, -0.0]
    out = np.empty((4, x.size))
    lanes(x, y, out)
    np.save(sys.argv[1], out)
    asm = "".join(lanes.inspect_asm().values())
    print(json.dumps({"zmm": asm.count("zmm")}))
    """
)


def run_with_features(features: str, script: str, out, cache=None) -> dict:
    """Run script (argv[1]: out) in a fresh process with numba's CPU features and, if given,
    its cache folder; returns the JSON of its last line of output."""
    env = dict(os.environ, NUMBA_CPU_FEATURES=features)
    if cache is not None:
        env["NUMBA_CACHE_DIR"] = str(cache)
    done = subprocess.run(
        [sys.executable, "-c", script, str(out)], env=env, capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


@needs_avx512
def test_the_transcendentals_give_the_same_bits_at_512_and_256_bit(tmp_path):
    host = compile_settings.wide_features(host_features())
    narrow = host.removesuffix(WIDE) + NARROW
    wide = run_with_features(host, TRANSCENDENTALS, tmp_path / "wide.npy", tmp_path / "c1")
    plain = run_with_features(narrow, TRANSCENDENTALS, tmp_path / "narrow.npy", tmp_path / "c2")
    assert wide["zmm"] > 0 and plain["zmm"] == 0  # the two builds do differ in width
    a, b = np.load(tmp_path / "wide.npy"), np.load(tmp_path / "narrow.npy")
    assert np.isnan(a[3, 0]) and np.isfinite(np.delete(a.ravel(), 3 * a.shape[1])).all()  # 0/0
    assert a.tobytes() == b.tobytes()


# One tune-sized call of the UKF as the tuner makes it (Table 1 and random σ's, some of whose
# filters are lost or diverge; the NEES against the truth on) in a fresh process with the
# features given: the poses on the grid and the filter-steps.
KERNEL = textwrap.dedent(
    """
    import json, sys
    import numpy as np
    from odobench.estimator.noise import TABLE1
    from odobench.optimize.tuning.evaluation import Evaluator
    from odobench.sim.datasets import load_dataset
    from odobench.sim.drive import default_vehicle
    from odobench.sim.sensors.config import SensorConfig

    cases = load_dataset("DSE", cache=CACHE).cases
    ev = Evaluator(cases, SensorConfig.parse("real-um7"), reps=4, seed=0, purpose="tune",
                   r_xy=default_vehicle().geometry.r_xy)
    rng = np.random.default_rng(3)
    swarm = 10.0 ** rng.uniform(-5.0, 0.0, (8, 7))
    swarm[0] = TABLE1.tuned()
    result = ev.evaluate_sigmas(swarm)
    np.save(sys.argv[1], result.poses)
    print(json.dumps({"steps": result.filter_steps}))
    """
)


@pytest.mark.slow
@needs_avx512
def test_the_ukf_gives_the_same_bits_at_512_and_256_bit(tmp_path, drive_cache):
    host = compile_settings.wide_features(host_features())
    narrow = host.removesuffix(WIDE) + NARROW
    script = KERNEL.replace("CACHE", repr(str(drive_cache)))
    # the 512-bit kernel from the user's cache, where the default suite put it (one cold
    # compile less); the 256-bit one compiles into a folder of its own
    wide = run_with_features(host, script, tmp_path / "wide.npy")
    plain = run_with_features(narrow, script, tmp_path / "narrow.npy", tmp_path / "c2")
    a, b = np.load(tmp_path / "wide.npy"), np.load(tmp_path / "narrow.npy")
    assert np.isfinite(a).any() and np.isnan(a).any()  # kept and lost filters alike
    assert wide == plain
    assert a.tobytes() == b.tobytes()
