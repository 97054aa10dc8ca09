"""Score noise parameters on a dataset: many filter configurations × test cases × repetitions
in one batched UKF call, reduced to the criteria of ``optimize.tuning.metrics`` on the fly.

All configurations are scored on the same noise realizations (common random numbers): the
measurements are drawn once per (test case, repetition) and shared through the filter's row
index. A filter that diverges or is lost (``estimator.ukf``) scores ``PENALTY_M`` of position
error (and ``PENALTY_DEG`` of orientation error) from that step on — finite, so a swarm can rank
it; finite errors are clipped at the same penalties, so a runaway filter never scores worse
than a flagged one and a flagged one never better. Every evaluation also carries the share of
lost filters, the mean NIS (χ² expectation 9) and the mean NEES of (v, ω, β) against the
Drives' truth (expectation 3) per configuration.
"""

import os
import zlib
from collections.abc import Sequence

import numpy as np

from odobench.errors import OdobenchError
from odobench.estimator.noise import noise_diagonals
from odobench.estimator.ukf import run_filters
from odobench.optimize.tuning.metrics import (
    Evaluation,
    criteria,
    distance_grid,
    grid_samples,
    pose_errors,
)
from odobench.sim.record import Drive
from odobench.sim.sensors.config import SensorConfig
from odobench.sim.sensors.corrupt import corrupt, drive_world, fleet

PURPOSES = ("tune", "validate")
SEED_MAX = 2**32 - 1  # numpy's legacy seeding (pyswarms) takes 32 bits
MEMORY_SHARE = 0.5  # of the available memory one evaluation's arrays may take


def noise_seed(seed: int, purpose: str) -> int:
    """The experiment seed of one purpose: tuning and validation never share noise."""
    if purpose not in PURPOSES:
        raise OdobenchError(f"noise purpose must be one of {PURPOSES}, got {purpose!r}")
    if (
        not isinstance(seed, (int, np.integer))
        or isinstance(seed, bool)
        or not 0 <= seed <= SEED_MAX
    ):
        raise OdobenchError(f"seed must be an integer in 0..{SEED_MAX}, got {seed!r}")
    ss = np.random.SeedSequence(int(seed), spawn_key=(zlib.crc32(purpose.encode()),))
    return int(ss.generate_state(1, np.uint32)[0])


def available_memory() -> int:
    """Bytes of memory available now (physical pages not in use)."""
    return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")


def check_memory(nbytes: int, what: str) -> None:
    """Refuse, before allocating, arrays that would not fit: the message names the input."""
    limit = MEMORY_SHARE * available_memory()
    if nbytes > limit:
        raise OdobenchError(
            f"{what} needs {nbytes / 2**30:.1f} GiB, more than {limit / 2**30:.1f} GiB "
            f"({MEMORY_SHARE:.0%} of the memory available); lower it"
        )


class Evaluator:
    """Test cases × repetitions of noisy measurements, ready to score configurations.

    cases: Drives (DSA maneuvers or DSE segments) of one world; reps: repetitions per case;
    seed and purpose pick the noise (``noise_seed``); r_xy: (4, 2) m, the nominal wheel
    positions (each repetition's filters assume them off by its vehicle's calibration error);
    grid_step: m.
    """

    def __init__(
        self,
        cases: Sequence[Drive],
        config: SensorConfig,
        *,
        reps: int,
        seed: int,
        purpose: str,
        r_xy: np.ndarray,
        grid_step: float = 0.25,
    ):
        if not cases:
            raise OdobenchError("evaluation: no test cases")
        if not isinstance(reps, (int, np.integer)) or reps < 1:
            raise OdobenchError(f"reps must be an integer >= 1, got {reps!r}")
        self.cases, self.config, self.reps = list(cases), config, int(reps)
        self.seed, self.purpose, self.r_xy = seed, purpose, np.asarray(r_xy)
        self.dt = self.cases[0].meta.sample_time
        self.grid = distance_grid(max(d.distance for d in self.cases), grid_step)
        n_series = len(self.cases) * self.reps
        t_max = max(len(d.t) for d in self.cases)
        check_memory(n_series * t_max * 9 * 8, f"reps = {self.reps} ({n_series} noisy series)")
        self.measurements = np.zeros((n_series, t_max, 9))
        self.lengths = np.empty(n_series, np.int64)
        self.record_at = np.empty((n_series, len(self.grid) + 1), np.int64)
        self.reached = np.empty((n_series, len(self.grid)), bool)
        self.start = np.empty((n_series, 3))
        self.twist = np.zeros((n_series, t_max, 3))  # true v, ω, β for the NEES
        # the wheel positions each series' filters assume: the nominal ones, off by the
        # calibration error of the repetition's vehicle (the world's, ``sim.sensors.fleet``)
        self.filter_r_xy = np.empty((n_series, 4, 2))
        truth = np.empty((len(self.cases), len(self.grid) + 1, 3))
        experiment = noise_seed(seed, purpose)
        for c, drive in enumerate(self.cases):
            rows = slice(c * self.reps, (c + 1) * self.reps)
            self.measurements[rows, : len(drive.t)] = corrupt(
                drive, config, seed=experiment, reps=self.reps
            )
            vehicles = fleet(drive, config, seed=experiment, reps=self.reps)
            self.filter_r_xy[rows] = self.r_xy[None] + vehicles.wheel_offset
            idx, reached = grid_samples(drive.dist, self.grid)
            self.record_at[rows] = np.append(idx, len(drive.t) - 1)
            self.reached[rows] = reached
            self.lengths[rows] = len(drive.t)
            self.start[rows] = (drive.x[0], drive.y[0], drive.yaw[0])
            self.twist[rows, : len(drive.t)] = np.stack([drive.v, drive.omega, drive.beta], axis=1)
            at = np.append(idx, len(drive.t) - 1)
            truth[c] = np.stack([drive.x[at], drive.y[at], drive.yaw[at]], axis=1)
        self.truth = np.repeat(truth, self.reps, axis=0)  # (K, G+1, 3)
        worlds = {drive_world(d).content_hash for d in self.cases}
        if len(worlds) > 1:
            raise OdobenchError("evaluation: the test cases come from different worlds")
        self.world = drive_world(self.cases[0])

    @property
    def samples_per_configuration(self) -> int:
        """Filter-steps one configuration costs (every case × repetition)."""
        return int((self.lengths - 1).sum())

    def kernel_arguments(self, q_diag: np.ndarray, r_diag: np.ndarray, *, nees: bool) -> dict:
        """The keyword arguments of ``run_filters`` that score P configurations (Q, R
        diagonals (P, 10), (P, 9)): every series once per configuration, by series, then
        configuration (the kernel schedules them longest first)."""
        n_conf, n_series = len(q_diag), len(self.lengths)
        return dict(
            measurements=self.measurements,
            rows=np.repeat(np.arange(n_series), n_conf),
            q_diag=np.tile(q_diag, (n_series, 1)),
            r_diag=np.tile(r_diag, (n_series, 1)),
            start_poses=self.start,
            r_xy=self.filter_r_xy,
            dt=self.dt,
            lengths=self.lengths,
            record_at=self.record_at,
            truth=self.twist if nees else None,
        )

    def evaluate(self, q_diag: np.ndarray, r_diag: np.ndarray, *, nees: bool = True) -> Evaluation:
        """Score P configurations given by Q, R diagonals (P, 10), (P, 9); nees=False skips the
        NEES against the truth (nees_mean NaN: a tuner's cost does not read it, and the kernel's
        per-step check against the truth is scalar code)."""
        n_conf, n_series = len(q_diag), len(self.lengths)
        # poses and errors on the grid, several arrays of (P, K, G+1, 3)
        grid_bytes = n_conf * n_series * self.record_at.shape[1] * 3 * 8 * 6
        check_memory(grid_bytes, f"{n_conf} configurations × {n_series} series")
        result = run_filters(**self.kernel_arguments(q_diag, r_diag, nees=nees))
        # (P, K, …) in C order as before: numpy sums pairwise only along a contiguous axis
        poses = np.ascontiguousarray(result.poses.reshape(n_series, n_conf, -1, 3).swapaxes(0, 1))
        pos, yaw = pose_errors(poses, self.truth)

        def per_configuration(values: np.ndarray) -> np.ndarray:
            return np.ascontiguousarray(values.reshape(n_series, n_conf).T)

        crit = criteria(
            pos[..., :-1],
            yaw[..., :-1],
            self.reached,
            pos[..., -1],
            yaw[..., -1],
            per_configuration(result.diverged),
            self.grid,
            lost=per_configuration(result.lost),
            nis=(per_configuration(result.nis_sum), per_configuration(result.nis_count)),
            nees=(per_configuration(result.nees_sum), per_configuration(result.nees_count)),
        )
        return Evaluation(
            crit, pos[..., :-1], yaw[..., :-1], self.reached, poses, result.filter_steps
        )

    def tracks(self, sigmas: np.ndarray) -> np.ndarray:
        """Whole pose tracks (P, K, T_max, 3) of P configurations of σ's (P, 7), NaN beyond
        each series' length (for views and exports; scoring uses the grid only)."""
        q, r = noise_diagonals(np.atleast_2d(sigmas))
        n_conf, n_series = len(q), len(self.lengths)
        result = run_filters(
            self.measurements,
            rows=np.repeat(np.arange(n_series), n_conf),
            q_diag=np.tile(q, (n_series, 1)),
            r_diag=np.tile(r, (n_series, 1)),
            start_poses=self.start,
            r_xy=self.filter_r_xy,
            dt=self.dt,
            lengths=self.lengths,
        )
        return result.poses.reshape(n_series, n_conf, -1, 3).transpose(1, 0, 2, 3)

    def evaluate_sigmas(self, sigmas: np.ndarray, *, nees: bool = True) -> Evaluation:
        """Score P configurations of the 7 tuned σ's (P, 7) (nees: as ``evaluate``)."""
        q, r = noise_diagonals(np.atleast_2d(sigmas))
        return self.evaluate(q, r, nees=nees)
