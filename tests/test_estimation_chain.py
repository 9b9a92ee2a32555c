"""The estimation chain: the UKF, the fault detector and the wrench observer in one native call per sample,
with the numbers of the blocks one by one."""

import dataclasses

import numpy as np
import pytest

from octospar.estimation.chain import EstimationChain
from octospar.estimation.ukf import UKF
from octospar.params import preset
from octospar.studies.flights import fly

CASES = {
    "rotor failure": dict(faults=dict(time_s=1.5, kind="failure", rotor=3)),
    "drop-out of every sensor": dict(sensors=dict(dropout=(1.0, 0.3), dropout_channels="all")),
    "drop-out of the position": dict(sensors=dict(dropout=(1.0, 0.3), dropout_channels="position")),
}


def _config(case: str):
    cfg = preset("octospar")
    cfg = dataclasses.replace(cfg, loop=dataclasses.replace(cfg.loop, controller="pose"))
    for section, values in CASES[case].items():
        cfg = dataclasses.replace(cfg, **{section: dataclasses.replace(getattr(cfg, section), **values)})
    return cfg


@pytest.mark.parametrize("case", CASES)
def test_the_chain_flies_the_bits_of_the_blocks_one_by_one(case):
    cfg = _config(case)
    taken = []

    def count(loop):  # (the chain's steps that it took, of all it was asked)
        chain = loop.chain
        original = chain.step

        def step(*a):
            out = original(*a)
            taken.append(out is not None)
            return out

        chain.step = step

    chained = fly(cfg, "worst-case", disturbance=10, duration_s=2.5, geometry="spar", seed=7, instrument=count)
    alone = fly(cfg, "worst-case", disturbance=10, duration_s=2.5, geometry="spar", seed=7,
                instrument=lambda loop: setattr(loop, "chain", None))  # fmt: skip
    assert 0.8 * len(taken) < sum(taken) < len(taken)  # most samples chained; the first (and the drop-out's) not
    assert np.array_equal(chained.result.x, alone.result.x)
    assert np.array_equal(chained.result.commands, alone.result.commands)
    assert [(e.kind, e.time_s) for e in chained.result.events] == [(e.kind, e.time_s) for e in alone.result.events]
    if case == "rotor failure":
        assert any(e.kind.name == "FAULT_DETECTED" for e in chained.result.events)


def test_blocks_of_ones_own_fly_without_the_chain():
    cfg = _config("rotor failure")
    seen = []

    class Measured:  # a state estimator of one's own: the chain is for the built-in three only
        def __init__(self):
            from octospar.estimation import MeasuredState

            self.inner = MeasuredState()

        def reset(self):
            self.inner.reset()

        def step(self, m, body_force):
            return self.inner.step(m, body_force)

    fly(cfg, "stabilization", duration_s=0.2, geometry="thesis", blocks={"estimator": Measured()},
        instrument=lambda loop: seen.append(loop.chain))  # fmt: skip
    assert seen == [None]


def test_a_block_that_replaced_its_arrays_is_linked_again():
    cfg = _config("rotor failure")
    loops = []
    fly(cfg, "stabilization", duration_s=0.5, geometry="thesis", instrument=loops.append)
    chain = loops[0].chain
    assert isinstance(chain, EstimationChain)
    ukf = chain.estimator.ukf
    assert isinstance(ukf, UKF) and ukf.x is chain._views["x"]  # linked: the state vector holds it
    obs = chain.observer
    obs.f1 = obs.f2 = np.arange(8.0)  # one array under two names, as the observer's start leaves it
    ukf.x = ukf.x + 1.0
    assert chain._link()
    assert ukf.x is chain._views["x"] and np.array_equal(chain._views["f2"], np.arange(8.0))
    assert np.array_equal(chain.state[:7], ukf.x)
