"""A drop-out of every sensor: the fault detector starts afresh, and the loop flies on its model."""

import dataclasses

import numpy as np

from octospar.design import vehicle_of
from octospar.estimation.fault import FaultDetector
from octospar.model.blocks import Estimate, Measurement
from octospar.params import preset

LEVEL = np.array([1.0, 0, 0, 0])


class _Residual:
    """Stands in for the IMU residual: noise, and rotor ``rotor``'s signature, ``size`` N, at ``at``."""

    def __init__(self, cam: np.ndarray, forces: np.ndarray, at: set[int], rotor: int = 2, size: float = 3.0):
        self.cam, self.forces, self.dt = cam, forces, 0.01
        self.at, self.signature = at, -cam[:, rotor] * np.sign(forces[rotor]) * size
        self.rng, self.k = np.random.default_rng(10000), -1

    def step(self, m, estimate, commands):
        self.k += 1
        if not m.valid:
            return None
        noise = self.rng.normal(0.0, 0.05, 6)
        return noise + self.signature if self.k in self.at else noise


def _watch(at: set[int], dropout: tuple[float, float], duration_s: float = 1.5):
    """The detector (persistence 50 ms, armed 0.2 s after the start or a drop-out) over a faked residual."""
    cfg = preset("octospar")
    settings = dataclasses.replace(cfg.fault_detection, persistence_s=0.05, arm_after_s=0.2)
    cam = vehicle_of(cfg).cam
    forces = vehicle_of(cfg).allocate(np.array([0, 0, cfg.vehicle.hover_force_N, 0, 0, 0]))
    det = FaultDetector(settings, cfg.vehicle, cfg.rotor, cam, 0.01)
    det.residual = _Residual(cam, forces, at)  # type: ignore[assignment]
    for k in range(round(duration_s / 0.01)):
        t = round(k * 0.01, 9)
        m = Measurement(t, np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3), LEVEL,
                        valid=not dropout[0] <= t < dropout[1])  # fmt: skip
        if det.step(m, Estimate(t, np.zeros(3), np.zeros(3), LEVEL, np.zeros(3)), forces) is not None:
            return det.rotor, t
    return None


def test_a_candidate_from_before_a_dropout_is_not_confirmed_by_one_sample_after_it():
    # the signature for 30 ms just before a drop-out of 0.5-0.6 s: a candidate, short of the 50 ms
    before = {47, 48, 49}
    assert _watch(before, (1.5, 1.5)) is None  # alone it is no fault
    # 0.79 s is the first sample watched after the drop-out (0.2 s after its last sample, 0.59 s)
    assert _watch(before, (0.5, 0.6)) is None  # its window held the samples from before (named at 0.79 s)
    assert _watch(before | {79}, (0.5, 0.6)) is None  # one sample does not complete the old candidate
    # a signature that persists after the drop-out is named, 50 ms after it begins
    assert _watch(before | set(range(79, 90)), (0.5, 0.6)) == (2, 0.84)
