"""One evaluation of the stress-controlled dynamics, and the time step (ab2, implicit, Heun or Euler).

An evaluation takes a configuration (positions, Lees-Edwards shift, tangential springs), builds
R_FU and its three right-hand sides, factorises once and solves once for all three columns,
computes the stress parts and sets the shear rate from stress control (Eqs. 3-5 of the paper):

    sigma = gammadot * eta_H + sigma_R,xy + sigma_C,xy  ->  gammadot = (sigma - sigma_R - sigma_C) / eta_H

with eta_H the hydrodynamic stress at unit rate (solvent included). The non-affine velocities are
then gammadot V_E + V_R + V_C.

Why the tangential springs are implicit (methods "implicit" and "ab2"): the tangential spring
(kt abar = 100 (sigma/sigma0) F0/a against a tangential resistance of order a log(1/delta))
relaxes in ~1e-2 / (sigma/sigma0) time units, and that, not accuracy, is what limits an explicit
step (LF_DEM's disp_max 1e-3 keeps it stable). With
the tangential springs taken backward-Euler over the step (their stiffness dt K joins R, same
sparsity, one factorisation), the step is limited by accuracy only; the normal spring and the
repulsion relax slowly (X^A(contact) / (kn abar) ~ 0.1-1) and stay explicit. Coulomb holds
exactly over the step (contacts that would pass mu F_n are re-solved as sliding).

Why "ab2" (implicit springs, positions by the variable-step second-order Adams-Bashforth rule
from this step's and the previous step's rates): with Euler positions the step's error in eta_r
is first order, -0.5 % at disp_max 5e-3 and linear in it, and it comes from the positions, not
the springs (a trapezoidal spring changed it by < 0.01 %). Adams-Bashforth needs no second
evaluation, and at four times the step it is more accurate than Euler positions at (0.78, 2)
(benchmarks/README.md "Step error"). It is stable on a decaying mode up to dt = tau, half Euler's
bound, hence tau_n / 2 below.

Time step: dt = min(disp_max / max(speed), disp_max / |gammadot|, gap_fraction (h+ + lambda) / |dh/dt|,
tau_n, dt_max), speeds being non-affine particle speeds, a |omega|, and contact sliding speeds;
tau_n = X^A(contact) / (kn abar) the relaxation time of the stiffest normal spring. For the
implicit methods dt is chosen from the previous step's rates (at most doubling). Heun (explicit
predictor-corrector, second order) evaluates at the start and at the Euler-predicted end of the
step and averages; Euler is LF_DEM's explicit scheme.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from numba import njit

from forcespace.simulate.contacts import tangential_rate
from forcespace.simulate.geometry import neighbour_pairs, wrap_positions
from forcespace.simulate.params import NORMAL_WEIGHT, IntegratorParameters, ModelParameters, kn_of
from forcespace.simulate.resistance import Pattern, assemble, coefficient_table
from forcespace.simulate.solver import Solver
from forcespace.simulate.stress import stress_parts

#: methods whose tangential springs are implicit (backward Euler over the step)
IMPLICIT = ("implicit", "ab2")

PHASES = ("neighbour", "assembly", "factorization", "solve", "stress", "contacts", "output")

#: largest rank of a Woodbury re-solve: it solves k + 3 columns with the step's factor, and on these
#: matrices one column costs 1/17 to 1/25 of a factorisation (CHOLMOD supernodal, N = 500-8000;
#: SuperLU 1/28-1/41), so past this a re-solve refactorises (flips grow with N: k ~ 5-12 at N = 2000)
MAX_RANK = 16


class Timers(dict):
    """Wall time per phase (s) and counters."""

    def __init__(self):
        super().__init__({p: 0.0 for p in PHASES})
        self.evaluations = 0
        self.steps = 0
        self.rebuilds = 0
        self.coulomb_resolves = 0
        self.factorizations = 0

    def add(self, phase, t0):
        t1 = time.perf_counter()
        self[phase] += t1 - t0
        return t1


@dataclass
class Evaluation:
    shear_rate: float
    velocity: np.ndarray  # (N, 3) non-affine (u_x, u_y, omega - omega_inf)
    solutions: np.ndarray  # (3N, 3) per unit rate, repulsion, contact
    stress: np.ndarray  # (3, 3) rows hydro at unit rate, repulsive, contact; cols xx, xy, yy
    sep: np.ndarray
    gap: np.ndarray
    sq: np.ndarray
    lg: np.ndarray
    frep: np.ndarray
    fn: np.ndarray
    ft: np.ndarray
    spring: np.ndarray
    state: np.ndarray
    interacting: np.ndarray
    spring_rate: np.ndarray
    gap_rate: np.ndarray
    k_eff: np.ndarray  # (M, 2) dt kn abar, dt kt abar of implicit springs (0 when explicit)
    slide: np.ndarray | None = None  # (M) Coulomb flags of the final re-solve (see `assemble`)

    def stress_tensor(self):
        """Total, hydro, repulsive and contact stress (xx, xy, yy) at this shear rate (sigma0)."""
        hyd = self.shear_rate * self.stress[0]
        con = self.stress[2] + self.shear_rate * self.stress[3]
        return hyd + self.stress[1] + con, hyd, self.stress[1], con

    def contact_force_increment(self):
        """Force on i from j added by the implicit springs over the step (M, 2), F0."""
        r = np.sqrt((self.sep**2).sum(axis=1))
        n = self.sep / r[:, None]
        t = np.c_[-n[:, 1], n[:, 0]]
        return (self.k_eff[:, 0] * self.gap_rate)[:, None] * n + (self.k_eff[:, 1] * self.spring_rate)[
            :, None
        ] * t


@dataclass
class PreviousRates:
    """The rates of the step before (ab2): shear rate, non-affine velocities (N, 3) and its dt."""

    shear_rate: float
    velocity: np.ndarray
    dt: float


def adams_bashforth_rates(shear_rate, velocity, dt, previous: PreviousRates | None):
    """Shear rate and non-affine velocities (N, 3) of a variable-step second-order Adams-Bashforth
    step: this step's rates extrapolated to its midpoint with the previous step's,
    f + (dt / (2 dt_prev)) (f - f_prev). Without a previous step (a start or a restart from a
    snapshot): this step's, an Euler step.

    shear_rate in gammadot0, velocity (N, 3) (velocities in a gammadot0 and the angular one in gammadot0), dt
    in 1/gammadot0; returns the shear rate and (N, 3) in those units.
    """
    if previous is None or not previous.dt > 0:
        return shear_rate, velocity
    w = 0.5 * dt / previous.dt
    return (1 + w) * shear_rate - w * previous.shear_rate, (1 + w) * velocity - w * previous.velocity


@njit(cache=True)
def _pair_rates(pi, pj, sep, vel, radius, gammadot, state, inter):
    """Contact sliding rate ds/dt (0 where not in contact) and gap rate dh/dt of each pair."""
    m = pi.shape[0]
    srate = np.zeros(m)
    hrate = np.zeros(m)
    w_inf = -0.5 * gammadot
    for k in range(m):
        if not inter[k]:
            continue
        i = pi[k]
        j = pj[k]
        dvx = vel[j, 0] - vel[i, 0] + gammadot * sep[k, 1]
        dvy = vel[j, 1] - vel[i, 1]
        r = math.sqrt(sep[k, 0] ** 2 + sep[k, 1] ** 2)
        nx = sep[k, 0] / r
        ny = sep[k, 1] / r
        hrate[k] = dvx * nx + dvy * ny
        if state[k] > 0:
            srate[k] = tangential_rate(
                dvx, dvy, nx, ny, radius[i], radius[j], vel[i, 2] + w_inf, vel[j, 2] + w_inf
            )
    return srate, hrate


class System:
    """Particles in a Lees-Edwards box with the model's interactions; evaluates and steps."""

    def __init__(
        self,
        radius,
        box,
        sigma,
        model: ModelParameters,
        integrator: IntegratorParameters,
        timers: Timers | None = None,
    ):
        self.radius = np.ascontiguousarray(radius, dtype=float)
        self.n = self.radius.size
        self.box = np.asarray(box, float)
        self.area = float(self.box[0] * self.box[1])
        self.sigma = float(sigma)
        self.model = model
        self.integ = integrator
        self.kn = kn_of(model, sigma)
        self.kt = model.kt_ratio * self.kn
        self.solver = Solver(integrator.solver)
        self.timers = timers or Timers()
        self.h_coefficient = 6 if model.rotation_stresslet == "YH" else 8  # rows of lubrication.XA..YM
        self.pi = self.pj = None
        self._k_factored = None  # tangential stiffness inside the last factorised matrix
        # the bound that set a step ("doubling": dt at most doubles; "unknown": dt_next from a
        # checkpoint or rescaled by a stiffness change) and the bounds, for benchmarks/step_limits.py
        self._next_limit = ("unknown", {})
        self.step_limit, self.step_bounds = "unknown", {}

    def set_stiffness(self, kn: float) -> None:
        """Normal spring constant kn (F0/a), and kt = kt_ratio kn (the tuned rule changes them)."""
        self.kn = float(kn)
        self.kt = self.model.kt_ratio * self.kn

    # ------------------------------------------------------------------ neighbour list
    def rebuild(self, pos, shift, spring=None):
        """New Verlet list; springs of persisting pairs are carried over. Returns the new springs."""
        t0 = time.perf_counter()
        pi, pj = neighbour_pairs(pos, self.radius, self.box, shift, self.model.lub_max_gap, self.integ.skin)
        new_spring = np.zeros(pi.size)
        if spring is not None and self.pi is not None and np.any(spring != 0):
            old_keys = self.pi * self.n + self.pj
            keys = pi * self.n + pj
            idx = np.searchsorted(old_keys, keys)
            idx = np.minimum(idx, old_keys.size - 1)
            found = old_keys[idx] == keys
            new_spring[found] = spring[idx[found]]
        self.pi, self.pj = pi, pj
        self.coef = coefficient_table(self.radius, pi, pj)
        self.pattern = Pattern(self.n, pi, pj)
        amax = float(self.radius.max())
        self.list_range = 2 * amax * (1 + 0.5 * self.model.lub_max_gap) + self.integ.skin
        self.na_disp = np.zeros((self.n, 2))
        self.strain_since = 0.0
        self.timers.rebuilds += 1
        self.timers.add("neighbour", t0)
        return new_spring

    def needs_rebuild(self):
        dmax = float(np.sqrt((self.na_disp**2).sum(axis=1)).max()) if self.n else 0.0
        return 2 * dmax + abs(self.strain_since) * self.list_range > self.integ.skin

    # ------------------------------------------------------------------ evaluation
    def evaluate(self, pos, shift, spring, dt=0.0) -> Evaluation:
        """Velocities, shear rate and stresses; with dt > 0 the tangential springs are implicit.

        Coulomb over the step is a small complementarity problem, solved by re-solving: a sticking
        contact whose force would pass mu F_n within the step slides (force +-mu F_n, no
        tangential stiffness); a sliding contact whose slip runs against its friction force sticks
        (otherwise explicit sliding chatters back and forth in jammed packings). A re-solve only
        changes the tangential stiffness of the flipped contacts, so it reuses the step's
        factorisation through a Woodbury correction of that rank (both solver backends)."""
        slide = np.zeros(self.pi.size)
        ev = self._evaluate(pos, shift, spring, dt, slide)
        if dt > 0:
            for _ in range(10):
                f_end = ev.ft + ev.k_eff[:, 1] * ev.spring_rate
                over = (ev.state == 1) & (np.abs(f_end) > self.model.mu * ev.fn)
                back = (ev.state == 2) & (np.sign(ev.ft) * ev.spring_rate < 0) & (slide != 2)
                if not (over.any() or back.any()):
                    break
                self.timers.coulomb_resolves += 1
                slide[over] = np.sign(f_end[over])
                slide[back] = 2.0
                ev = self._evaluate(pos, shift, spring, dt, slide, low_rank=True)
        ev.slide = slide
        return ev

    def _tangential_directions(self, sep, k):
        """Columns g_s (3N x len(k), dense) of the contacts k: the tangential stretch rate is
        g_s . V, and an implicit spring adds dt kt abar g_s g_s^T to R."""
        nrm = sep[k] / np.linalg.norm(sep[k], axis=1)[:, None]
        tx, ty = -nrm[:, 1], nrm[:, 0]
        i, j = self.pi[k], self.pj[k]
        cols = np.zeros((3 * self.n, k.size))
        c = np.arange(k.size)
        for row, val in ((3 * i, -tx), (3 * i + 1, -ty), (3 * i + 2, -self.radius[i])):
            cols[row, c] = val
        for row, val in ((3 * j, tx), (3 * j + 1, ty), (3 * j + 2, -self.radius[j])):
            cols[row, c] = val
        return cols

    def _evaluate(self, pos, shift, spring, dt, slide, low_rank=False) -> Evaluation:
        """One assembly and solve; with `low_rank` (same positions and dt as the matrix last
        factorised) the solve is a correction of that factor by the changed tangential stiffnesses,
        unless more than MAX_RANK contacts changed."""
        tm = self.timers
        m = self.model
        t0 = time.perf_counter()
        vals, rhs, sep, gap, sq, lg, frep, fn, ft, s_out, state, inter, k_eff, affine = assemble(
            pos,
            self.radius,
            self.pi,
            self.pj,
            self.coef,
            self.box[0],
            self.box[1],
            shift,
            m.lub_regularization,
            m.lub_max_gap,
            m.lub_shift,
            m.lubrication_model == "tangential",
            m.repulsion_length,
            m.repulsion_scaled,
            spring,
            self.kn,
            self.kt,
            m.mu,
            dt,
            slide,
            NORMAL_WEIGHT[self.integ.normal_spring],
        )
        t0 = tm.add("assembly", t0)
        if low_rank:
            change = k_eff[:, 1] - self._k_factored
            k = np.flatnonzero(change)
            low_rank = k.size <= MAX_RANK
        if low_rank:
            sol = self.solver.solve_low_rank(rhs, self._tangential_directions(sep, k), change[k])
        else:
            self.solver.factorize(self.pattern, self.pattern.matrix(vals))
            self._k_factored = k_eff[:, 1]
            tm.factorizations += 1
            t0 = tm.add("factorization", t0)
            sol = self.solver.solve(rhs)
        t0 = tm.add("solve", t0)
        st = stress_parts(
            self.pi,
            self.pj,
            self.coef,
            sep,
            sq,
            lg,
            frep,
            fn,
            ft,
            state,
            inter,
            sol,
            self.area,
            self.h_coefficient,
            k_eff,
            affine,
            self.radius,
        )
        gammadot = (self.sigma - st[1, 1] - st[2, 1]) / (st[0, 1] + st[3, 1])
        vel = (gammadot * sol[:, 0] + sol[:, 1] + sol[:, 2]).reshape(self.n, 3)
        t0 = tm.add("stress", t0)
        srate, hrate = _pair_rates(self.pi, self.pj, sep, vel, self.radius, gammadot, state, inter)
        tm.add("contacts", t0)
        tm.evaluations += 1
        return Evaluation(
            gammadot, vel, sol, st, sep, gap, sq, lg, frep, fn, ft, s_out, state, inter, srate, hrate, k_eff
        )

    def time_step(self, ev: Evaluation) -> float:
        """The step the rates of `ev` allow (see the module's docstring). Records the bounds in
        `dt_bounds` ({"disp_max", "gap", "tau_n"}: the step each allows, inf where none applies)
        and which one set the step in `dt_limit` ("dt_max", "disp_max", "gap" or "tau_n")."""
        ig = self.integ
        v = ev.velocity
        speed = max(
            float(np.sqrt(v[:, 0] ** 2 + v[:, 1] ** 2).max()),
            float((self.radius * np.abs(v[:, 2])).max()),
            float(np.abs(ev.spring_rate).max()) if ev.spring_rate.size else 0.0,
            abs(ev.shear_rate),
        )
        bounds = dict(disp_max=math.inf if speed == 0 else ig.disp_max / speed, gap=math.inf, tau_n=math.inf)
        dt = ig.dt_max if speed == 0 else min(ig.dt_max, ig.disp_max / speed)
        limit = "disp_max" if dt < ig.dt_max else "dt_max"
        if ev.gap_rate.size:
            hr = np.abs(ev.gap_rate[ev.interacting])
            if hr.size:
                room = ig.gap_fraction * (
                    np.maximum(ev.gap[ev.interacting], 0.0) + self.model.repulsion_length
                )
                with np.errstate(divide="ignore"):
                    bounds["gap"] = float(np.min(np.where(hr > 0, room / np.where(hr > 0, hr, 1.0), np.inf)))
                    limit = "gap" if bounds["gap"] < dt else limit
                    dt = min(dt, bounds["gap"])
        contact = ev.state > 0
        bounded = self.integ.normal_spring == "explicit" or self.integ.tau_fraction is not None
        if contact.any() and bounded:
            # explicit normal springs: stay below the relaxation time (squeeze resistance at
            # contact over kn abar) of the stiffest contact (Euler is stable below twice that)
            abar = 0.5 * (self.radius[self.pi[contact]] + self.radius[self.pj[contact]])
            tau = self.coef[contact, 0, 0] * ev.sq[contact] / (self.kn * abar)
            # Adams-Bashforth 2 is stable on a decaying mode up to dt = tau, Euler up to 2 tau
            fraction = (
                ig.tau_fraction if ig.tau_fraction is not None else (0.5 if ig.method == "ab2" else 1.0)
            )
            bounds["tau_n"] = float(tau.min()) * fraction
            limit = "tau_n" if bounds["tau_n"] < dt else limit
            dt = min(dt, bounds["tau_n"])
        self.dt_bounds, self.dt_limit = bounds, limit
        return dt

    def _flow(self, pos, gammadot, vel):
        u = vel[:, :2].copy()
        u[:, 0] += gammadot * (pos[:, 1] - 0.5 * self.box[1])
        return u

    def step(self, state):
        """Advance `state` (pos, shift, strain, time, spring) by one step; return (start evaluation, dt).

        With `ab2` the state also carries the previous step's rates (`previous_rates`)."""
        pos0, shift0, s0 = state["pos"], state["shift"], state["spring"]
        implicit = self.integ.method in IMPLICIT
        if implicit:
            dt = state.get("dt_next") or 0.0
            limit = self._next_limit
            if dt <= 0:  # first step: the explicit rates set the step
                dt = self.time_step(self.evaluate(pos0, shift0, s0))
                limit = self.dt_limit, self.dt_bounds
            e0 = self.evaluate(pos0, shift0, s0, dt)
        else:
            e0 = self.evaluate(pos0, shift0, s0)
        t0 = time.perf_counter()
        if implicit:
            bound = self.time_step(e0)
            self._next_limit = (self.dt_limit if bound <= 2.0 * dt else "doubling", self.dt_bounds)
            state["dt_next"] = min(bound, 2.0 * dt)
        else:
            dt = self.time_step(e0)
            limit = self.dt_limit, self.dt_bounds
        # which bound set this step's dt, and the bounds (for implicit methods the previous step's)
        self.step_limit, self.step_bounds = limit
        ly, lx = self.box[1], self.box[0]
        self.timers.add("contacts", t0)
        if self.integ.method in ("euler", "implicit", "ab2"):
            # one evaluation; ab2 extrapolates its rates with the previous step's, Euler takes them
            rate, vel = e0.shear_rate, e0.velocity
            if self.integ.method == "ab2":
                rate, vel = adams_bashforth_rates(rate, vel, dt, state.get("previous_rates"))
                state["previous_rates"] = PreviousRates(e0.shear_rate, e0.velocity, dt)
            pos = pos0 + dt * self._flow(pos0, rate, vel)
            dstrain = dt * rate
            spring = e0.spring + dt * e0.spring_rate
            na = vel[:, :2] * dt
        else:
            u0 = self._flow(pos0, e0.shear_rate, e0.velocity)
            pos1 = pos0 + dt * u0
            shift1 = shift0 + dt * e0.shear_rate * ly
            e1 = self.evaluate(pos1, shift1, e0.spring + dt * e0.spring_rate)
            t0 = time.perf_counter()
            u1 = self._flow(pos1, e1.shear_rate, e1.velocity)
            pos = pos0 + 0.5 * dt * (u0 + u1)
            dstrain = 0.5 * dt * (e0.shear_rate + e1.shear_rate)
            spring = np.where(e1.state > 0, e0.spring + 0.5 * dt * (e0.spring_rate + e1.spring_rate), 0.0)
            na = 0.5 * dt * (e0.velocity[:, :2] + e1.velocity[:, :2])
            self.timers.add("contacts", t0)
        shift = math.fmod(shift0 + dstrain * ly, lx)
        if shift < 0:
            shift += lx
        wrap_positions(pos, lx, ly, shift)
        self.na_disp += na
        self.strain_since += dstrain
        state.update(
            pos=pos, shift=shift, strain=state["strain"] + dstrain, time=state["time"] + dt, spring=spring
        )
        self.timers.steps += 1
        return e0, dt
