"""A flowing state continued in memory with a chosen integrator: the time-step benchmarks and tests.

`State` is everything the dynamics needs to continue (positions, Lees-Edwards shift, tangential
springs and the neighbour list they refer to), unlike a sim.nc snapshot, which has no springs.
`Trajectory` steps it without output, schedule or jam test, recording (strain, time, shear rate)
per step, so that two integrators can be compared over the same window from the same state.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from forcespace.simulate.initial import random_configuration
from forcespace.simulate.integrator import System, Timers
from forcespace.simulate.params import IntegratorParameters, ModelParameters


@dataclass
class State:
    """radius (N), box (2), pos (N, 2) in a; shift (a); spring (M) per pair (pi, pj) of the list."""

    radius: np.ndarray
    box: np.ndarray
    pos: np.ndarray
    shift: float
    spring: np.ndarray
    pi: np.ndarray
    pj: np.ndarray

    def perturbed(self, size: float, seed: int = 0) -> State:
        """The same state with every position moved by `size` (a) in a random direction."""
        angle = np.random.default_rng(seed).uniform(0, 2 * np.pi, len(self.radius))
        return replace(self, pos=self.pos + size * np.c_[np.cos(angle), np.sin(angle)])


def random_state(n, phi, seed, model: ModelParameters | None = None) -> State:
    """A seeded random configuration (forcespace.simulate.initial) without springs.

    The state's radius (n,), box (2,) and positions (n, 2) in a; its neighbour pairs pi, pj (M,) with springs
    (M,) zero.
    """
    model = model or ModelParameters()
    radius, box, pos = random_configuration(n, phi, seed, model.size_ratio)
    system = System(radius, box, 1.0, model, IntegratorParameters(), Timers())
    spring = system.rebuild(pos, 0.0)
    return State(radius, np.asarray(box, float), pos, 0.0, spring, system.pi, system.pj)


class Jammed(RuntimeError):
    """The shear rate collapsed before the strain was reached."""


class Trajectory:
    """One state stepped at imposed stress sigma (sigma0) with one integrator and model."""

    def __init__(
        self, start: State, sigma, integrator: IntegratorParameters, model: ModelParameters | None = None
    ):
        self.system = System(start.radius, start.box, sigma, model or ModelParameters(), integrator, Timers())
        self.sigma = float(sigma)
        self.system.pi, self.system.pj = start.pi, start.pj  # the springs carried onto a fresh list
        spring = self.system.rebuild(start.pos, start.shift, start.spring)
        self.state = dict(pos=start.pos.copy(), shift=start.shift, strain=0.0, time=0.0, spring=spring)
        self.samples = [(0.0, 0.0, np.nan)]  # (strain, time, shear rate at the step's start)
        self.cpu = 0.0  # CPU seconds of this process spent stepping

    def run_to(self, strain, jam_time: float = 100.0) -> Trajectory:
        """Step until `strain`; raises Jammed when the strain advances by less than 1e-4 in
        `jam_time` (1/gammadot0), since then it may never get there."""
        c0 = time.process_time()
        st, system = self.state, self.system
        mark = (st["time"], st["strain"])
        while st["strain"] < strain:
            if st["time"] - mark[0] > jam_time:
                if st["strain"] - mark[1] < 1e-4:
                    self.cpu += time.process_time() - c0
                    raise Jammed(f"strain {st['strain']:.4g}: less than 1e-4 in {jam_time:g} time units")
                mark = (st["time"], st["strain"])
            if system.needs_rebuild():
                st["spring"] = system.rebuild(st["pos"], st["shift"], st["spring"])
            ev, _ = system.step(st)
            if not np.isfinite(ev.shear_rate):
                raise FloatingPointError(f"non-finite shear rate at strain {st['strain']:.6g}")
            self.samples.append((st["strain"], st["time"], ev.shear_rate))
        self.cpu += time.process_time() - c0
        return self

    def time_at(self, strain) -> float:
        """Time at which the strain passed `strain`, linear between the bracketing steps."""
        s, t, _ = np.array(self.samples).T
        return float(np.interp(strain, s, t))

    def viscosity(self, window) -> float:
        """eta_r over strain [0, window]: the time average sigma t(window) / window."""
        return self.sigma * self.time_at(window) / window

    def state_now(self) -> State:
        sy, st = self.system, self.state
        return State(sy.radius, sy.box, st["pos"].copy(), st["shift"], st["spring"].copy(), sy.pi, sy.pj)

    @property
    def steps(self) -> int:
        return self.system.timers.steps
