"""The default estimation blocks' sample in one native call: UKF, fault detector and wrench observer.

With a position fix and every block running, a sample takes the UKF's prediction and update, the fault
detector's residual, statistics and window, the wrench observer's step and the drop-out predictor's rotor
model: four compiled calls and the NumPy of the last, each with its Python around it, copying states in and
out. :class:`EstimationChain` makes them one call
(:func:`~octospar.estimation.symbolic.estimation_chain_function`, which calls the four as they are, so every
number has the bits of the calls one by one) on one state vector. The blocks' state arrays are views of that
vector, so each block still holds its own state, up to date, and steps on it itself where the chain does not
(the first samples, a drop-out, a non-finite number, a rotor just detected): a block that replaced an array
meanwhile has it copied into the vector at the next chained sample.
"""

from __future__ import annotations

import operator

import numpy as np

from octospar.estimation.blocks import RotorResponse, UKFEstimator
from octospar.estimation.fault import FaultDetector
from octospar.estimation.symbolic import CHAIN_INPUTS, chain_layout, estimation_chain_function
from octospar.estimation.ukf import UKF
from octospar.estimation.wrench import WrenchObserver
from octospar.model.blocks import Estimate, Measurement
from octospar.model.codegen import FastFunction

_IN = {k: i for i, k in enumerate(CHAIN_INPUTS)}
#: the blocks' state arrays in the chain's state vector: (block, attribute, name in :func:`chain_layout`)
_LINKS = (("ukf", "x", "x"), ("ukf", "P", "P"), ("estimator", "v", "v"), ("estimator", "w", "w"),
          ("residual", "_w", "w_prev"), ("rotors", "forces", "forces"), ("detector", "_mean", "mean"),
          ("detector", "_var", "var"), ("detector", "_window", "window"), ("predictor", "forces", "predicted"),
          ("force", "x", "xf"), ("force", "P", "Pf"),
          ("torque", "x", "xt"), ("torque", "P", "Pt"), ("observer", "f1", "f1"), ("observer", "f2", "f2"))  # fmt: skip


class EstimationChain:
    """:class:`~octospar.estimation.blocks.UKFEstimator`, :class:`~octospar.estimation.fault.FaultDetector` and
    :class:`~octospar.estimation.wrench.WrenchObserver` on a sample with a position fix, in one native call.

    Parameters
    ----------
    estimator, detector, observer
        The loop's blocks, compiled (:meth:`of` checks that they are).
    predictor
        The drop-out predictor's rotor model, stepped in the same call (None: there is none).
    """

    def __init__(self, estimator: UKFEstimator, detector: FaultDetector, observer: WrenchObserver,
                 predictor: RotorResponse | None = None):  # fmt: skip
        self.estimator, self.detector, self.observer, self.predictor = estimator, detector, observer, predictor
        n, window = observer.V.shape[1], len(detector._window)
        self._fn = fn = FastFunction(estimation_chain_function(n, window), kind="estimation")
        residual, observed = detector.residual._fast, observer._fast
        assert residual is not None and observed is not None
        for k, src in (("V_residual", residual.inputs[7]), ("p_residual", residual.inputs[8]),
                       ("V_observer", observed.inputs[8]), ("p_observer", observed.inputs[12])):  # fmt: skip
            fn.inputs[_IN[k]][...] = src  # the constants: the calls pass None for them
        if predictor is not None:
            fn.inputs[_IN["lag_predicted"]][...] = (predictor.a, 1 - predictor.a)  # RotorResponse's weights
        self.state = fn.inputs[0]  #: the state vector (every block's state arrays are views of it)
        layout = chain_layout(n, window)
        view = lambda at, shape: self.state[at : at + int(np.prod(shape))].reshape(shape, order="F")  # noqa: E731
        self._views = {k: view(*layout[k]) for k in layout}
        self._linked = tuple(self._views[name] for _, _, name in _LINKS)
        self._observer_at = layout["xf"][0]
        self._ukf: UKF | None = None  # the filter whose constants are in the buffers

    @classmethod
    def of(cls, estimator, detector, observer, predictor: RotorResponse | None = None) -> EstimationChain | None:
        """The chain of these blocks (and the predictor's rotor model, if given), or None unless they are the three
        built-in ones, compiled."""
        if (type(estimator) is UKFEstimator and type(detector) is FaultDetector and type(observer) is WrenchObserver
                and estimator.compiled and detector._stats is not None and detector.residual._fast is not None
                and observer._fast is not None):  # fmt: skip
            return cls(estimator, detector, observer, predictor)
        return None

    def _arrays(self) -> tuple | None:
        """The blocks' state arrays in the order of :data:`_LINKS` (None where a block has not started)."""
        est, det, obs = self.estimator, self.detector, self.observer
        ukf, fk, tk, res = est.ukf, obs.force, obs.torque, det.residual
        if ukf is None or fk is None or tk is None:
            return None
        predicted = self._views["predicted"] if self.predictor is None else self.predictor.forces
        return (ukf.x, ukf.P, est.v, est.w, res._w, res.rotors.forces, det._mean, det._var, det._window, predicted,
                fk.x, fk.P, tk.x, tk.P, obs.f1, obs.f2)  # fmt: skip

    def _link(self) -> bool:
        """Every block's state array a view of the state vector (the arrays a block replaced copied in first,
        all read before any is written: a block may hold one array under two names); False where a block
        has not started (its state is None), which the chain cannot step."""
        arrays = self._arrays()
        if arrays is None:
            return False
        if all(map(operator.is_, arrays, self._linked)):
            return True
        est, det, obs = self.estimator, self.detector, self.observer
        blocks = {"ukf": est.ukf, "estimator": est, "residual": det.residual, "rotors": det.residual.rotors,
                  "detector": det, "predictor": self.predictor, "force": obs.force, "torque": obs.torque,
                  "observer": obs}  # fmt: skip
        moved = []
        for (block, attribute, name), value in zip(_LINKS, arrays):
            if value is None and name != "mean":  # the detector's baseline starts at its first residual (a flag)
                return False
            if value is not None and value is not self._views[name]:
                moved.append((blocks[block], attribute, name, np.array(value, dtype=float)))
        for obj, attribute, name, value in moved:
            self._views[name][...] = value
            setattr(obj, attribute, self._views[name])
        return True

    def step(self, m: Measurement, body_force: np.ndarray, commands: np.ndarray) -> tuple[Estimate, int | None] | None:
        """The sample through the three blocks, or None (and nothing changed) where they must go one by one.

        Parameters
        ----------
        m
            The sample.
        body_force
            The commanded body force of the UKF's prediction [N].
        commands
            The rotor force commands acting from this sample on [N].

        Returns
        -------
        tuple or None
            The estimate with the observer's external wrench (zero where it is not finite), and None; or, at
            the sample the detector names a rotor (0-based), the estimate without a wrench and the rotor: the
            observer has not stepped then (the loop corrects its rotor model first).
        """
        if not m.position_valid or not self._link():
            return None
        est, det, fn = self.estimator, self.detector, self._fn
        ukf, rotors = est.ukf, det.residual.rotors
        assert ukf is not None and ukf._step is not None
        if ukf is not self._ukf:  # a new filter (the first, or after a restart): its constants
            for k, i in (("q_diag", 5), ("p_ukf", 6), ("r_diag", 9)):
                fn.inputs[_IN[k]][...] = ukf._step.inputs[i]
            self._ukf = ukf
        since, s = m.t - det._start, det.settings
        watching = det.rotor is None and since >= s.arm_after_s / 2
        flags = (1.0 if watching else 0.0, 1.0 if since >= s.arm_after_s else 0.0, 1.0 if det._mean is None else 0.0,
                 det._filled)  # fmt: skip
        alpha, robust = det.statistics_inputs()
        pr = self.predictor
        new, innovation, S, nis, wrench, info, z, d, sigma = fn(None, m.vector, body_force, rotors.acting(commands),
                                                                None if pr is None else pr.acting(commands), commands,
                                                                flags, alpha, robust)  # fmt: skip
        ok, gated, appended, finite_wrench, norm2 = info.tolist()
        if not ok:
            return None  # the blocks one by one: the UKF's fallbacks, the loop's handling of non-finite numbers
        rotors.push(commands)
        if pr is not None:
            pr.push(commands)
        state, at = self.state, self._observer_at
        state[:at] = new[:at]
        ukf.innovation, ukf.S, ukf.nis = innovation.copy(), S.copy(), float(nis[0])
        x = ukf.x.copy()
        rotor = None
        if gated:
            det._count += 1
            det._mean = self._views["mean"]
        if appended:
            det._filled = min(det._filled + 1, len(det._window))
            # |z|^2 summed in another order than numpy's differs by rounding only: far under the threshold,
            # the detector need not look
            below = norm2 < 0.99 * det.settings.threshold**2
            rotor = det.judge(m.t, z, d, sigma, self._views["forces"], below=below)
        if rotor is not None:
            return Estimate(m.t, x[:3], m.v, x[3:], m.w, covariance=ukf.P.copy()), rotor
        state[at:] = new[at:]
        wrench = wrench.copy() if finite_wrench else np.zeros(6)  # as the loop takes the observer's: zero if not finite
        return Estimate(m.t, x[:3], m.v, x[3:], m.w, wrench, ukf.P.copy()), None
