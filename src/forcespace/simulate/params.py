"""Parameters of the 2D LF-DEM model and of the integrator (docs/physics.md "Simulation").

Units: lengths in a (small radius), forces in F0, time in 1/gammadot0, stresses in sigma0.
In these units the one-body drag on particle i is a_i (U - U_inf) and the rotational drag
(4/3) a_i^3 (Omega - Omega_inf) (6 pi eta0 a_i and 8 pi eta0 a_i^3 divided by 6 pi eta0 a),
every lubrication resistance is the Jeffrey-Onishi function times 6 pi eta0, and a stress in
sigma0 is 6 pi times a force dipole per unit area (F0 a / a^2).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

STIFFNESS_RULES = ("scaled", "fixed", "tuned")


@dataclass
class ModelParameters:
    """The physical model. Defaults reproduce LF_DEM's 2D runs of the paper."""

    #: lubrication modes: "tangential" (squeeze + shear/pump, LF_DEM's) or "normal" (squeeze only)
    lubrication_model: str = "tangential"
    #: regularisation delta of the reduced gap, xi -> xi + delta
    lub_regularization: float = 1e-3
    #: lubrication acts for reduced gaps xi = 2 h / (a_i + a_j) below this
    lub_max_gap: float = 0.5
    #: subtract the cutoff value 1/(lub_max_gap + delta) from the squeeze 1/(xi + delta) (newer
    #: LF_DEM versions); the sample's LF_DEM version 00fa7cc0 does not (parity test), nor do we
    lub_shift: bool = False
    #: coefficient of the rotation -> stresslet coupling: "YH" (Jeffrey-Onishi, reciprocal to the
    #: torque from the strain) or "YM" (what LF_DEM's code uses; 0.04 % on eta_r in the sample)
    rotation_stresslet: str = "YH"
    #: screening length lambda of the repulsion (a)
    repulsion_length: float = 0.02
    #: LF_DEM's F0 * a_i a_j / (a_i + a_j) amplitude (True) or the paper's unscaled F0 (False)
    repulsion_scaled: bool = True
    #: normal spring constant kn (F0/a): "scaled" with the imposed stress, kn = kn_per_sigma *
    #: sigma/sigma0 (overlaps independent of the stress), "fixed", kn = `kn` at every stress
    #: (LF_DEM offers both; docs/contact_model.md compares them at phi = 0.80), or "tuned": from
    #: kn_per_sigma sigma, kn adapts during the transient so that the largest overlap approaches
    #: overlap_target, and is frozen for the production strain (the paper's rule; simulate.stiffness)
    contact_stiffness: str = "scaled"
    kn_per_sigma: float = 200.0
    kn: float = 10000.0
    #: the tuned rule's target of the production's largest overlap (a; the paper keeps overlaps
    #: below 0.03 a), the strain it starts adapting at (LF_DEM's start_adjust), the relaxation
    #: strain of kn (LF_DEM's memory_strain_k) and the trailing strain of the overlap statistics
    overlap_target: float = 0.03
    kn_start_strain: float = 0.2
    kn_memory_strain: float = 0.02
    kn_window_strain: float = 0.4
    #: a run whose production largest overlap exceeds (1 + overlap_tolerance) overlap_target is
    #: flagged (sim.nc `overlap_above_target`), whatever its stiffness rule
    overlap_tolerance: float = 0.2
    #: kt = kt_ratio * kn
    kt_ratio: float = 0.5
    #: Coulomb friction coefficient
    mu: float = 1.0
    #: radius ratio of the large particles (bidisperse, equal area fractions)
    size_ratio: float = 1.4

    def validate(self, where: str = "model") -> None:
        from forcespace.errors import UserError

        if self.lubrication_model not in ("tangential", "normal"):
            raise UserError(
                f"{where}: lubrication_model must be 'tangential' or 'normal', got {self.lubrication_model!r}"
            )
        if self.rotation_stresslet not in ("YH", "YM"):
            raise UserError(
                f"{where}: rotation_stresslet must be 'YH' or 'YM', got {self.rotation_stresslet!r}"
            )
        if self.contact_stiffness not in STIFFNESS_RULES:
            raise UserError(
                f"{where}: contact_stiffness must be one of {', '.join(STIFFNESS_RULES)}, "
                f"got {self.contact_stiffness!r}"
            )
        for name in (
            "lub_regularization",
            "lub_max_gap",
            "repulsion_length",
            "kn_per_sigma",
            "kn",
            "size_ratio",
            "overlap_target",
            "kn_memory_strain",
            "kn_window_strain",
        ):
            if not getattr(self, name) > 0:
                raise UserError(f"{where}: {name} must be > 0, got {getattr(self, name)!r}")
        for name in ("kt_ratio", "mu", "kn_start_strain", "overlap_tolerance"):
            if not getattr(self, name) >= 0:
                raise UserError(f"{where}: {name} must be >= 0, got {getattr(self, name)!r}")


@dataclass
class IntegratorParameters:
    """Time stepping and budgets."""

    #: "implicit" (Euler with backward-Euler contact springs, default: the stiff tangential spring
    #: no longer limits the step), "heun" (explicit second-order predictor-corrector) or "euler"
    #: (explicit, LF_DEM's scheme)
    method: str = "implicit"
    #: defaults of disp_max and gap_fraction: eta_r within 1.2 % RMS (1.9 % worst) of a 16x smaller
    #: step at 5.8 CPU s per strain (N = 500, phi 0.78, sigma 2); twice both: 2.9 % (benchmarks/README.md)
    #: largest displacement per step (a) of any particle relative to the flow, of any contact
    #: point sliding, and of the flow itself over a gap (gammadot dt <= disp_max)
    disp_max: float = 5e-3
    #: also limit the change of every interacting gap per step to this fraction of the gap plus
    #: the repulsion length, so that the stiff near-contact dynamics is resolved
    gap_fraction: float = 0.25
    #: largest time step (1/gammadot0); bounds the step when everything stops (jamming)
    dt_max: float = 10.0
    #: Verlet skin of the neighbour list (a); the list is rebuilt when any pair may have moved this
    skin: float = 0.3
    #: linear solver: "auto" (CHOLMOD if importable, else SuperLU), "cholmod", "superlu"
    solver: str = "auto"
    #: jammed when the mean shear rate over the last `jam_window` steps, spanning at least
    #: `jam_time` (1/gammadot0), is below sigma / jam_viscosity; inf never stops a run as jammed
    jam_viscosity: float = 1e5
    jam_window: int = 2000
    jam_time: float = 100.0
    #: step budget (None = none); a run stopped by it is truncated, never jammed
    max_steps: int | None = None
    #: an error when any overlap exceeds this (a): with soft contacts a limit of the model (the
    #: paper keeps overlaps below 0.03 a), with stiff ones a sign of a numerical blow-up
    blowup_overlap: float = 0.1

    def validate(self, where: str = "integrator") -> None:
        from forcespace.errors import UserError

        if self.method not in ("implicit", "heun", "euler"):
            raise UserError(f"{where}: method must be implicit, heun or euler, got {self.method!r}")
        if self.solver not in ("auto", "cholmod", "superlu"):
            raise UserError(f"{where}: solver must be auto, cholmod or superlu, got {self.solver!r}")
        for name in (
            "disp_max",
            "gap_fraction",
            "dt_max",
            "skin",
            "jam_viscosity",
            "blowup_overlap",
            "jam_time",
        ):
            if not getattr(self, name) > 0:
                raise UserError(f"{where}: {name} must be > 0, got {getattr(self, name)!r}")
        if self.max_steps is not None and not self.max_steps > 0:
            raise UserError(
                f"{where}: max_steps must be > 0 (or unset for no budget), got {self.max_steps!r}"
            )


@dataclass
class RunParameters:
    """One state point and its output schedule."""

    phi: float = 0.78
    sigma: float = 2.0
    n: int = 500
    strain: float = 4.0
    transient_strain: float = 1.0
    sample_interval: float = 0.01
    snapshot_interval: float = 0.25
    seed: int = 1
    #: wall-time safety net (None = none); a run stopped by it is truncated, never jammed
    max_wall_minutes: float | None = None
    checkpoint_minutes: float = 3.0
    model: ModelParameters = field(default_factory=ModelParameters)
    integrator: IntegratorParameters = field(default_factory=IntegratorParameters)

    def validate(self) -> None:
        from forcespace.errors import UserError

        if not 0 < self.phi < 0.9:
            raise UserError(f"phi must be in (0, 0.9), got {self.phi!r}")
        if not self.sigma > 0:
            raise UserError(f"sigma must be > 0, got {self.sigma!r}")
        if self.strain < 0:
            raise UserError(f"strain must be >= 0, got {self.strain!r}")
        if self.transient_strain < 0:
            raise UserError(f"transient_strain must be >= 0, got {self.transient_strain!r}")
        for name in ("sample_interval", "snapshot_interval"):
            if not getattr(self, name) > 0:
                raise UserError(f"{name} must be > 0, got {getattr(self, name)!r}")
        if self.max_wall_minutes is not None and not self.max_wall_minutes > 0:
            raise UserError(
                f"max_wall_minutes must be > 0 (or unset for no budget), got {self.max_wall_minutes!r}"
            )
        self.model.validate()
        self.integrator.validate()
        m, guard = self.model, self.integrator.blowup_overlap
        if m.contact_stiffness == "tuned" and not m.overlap_target < guard:
            raise UserError(
                f"overlap_target must be > 0 and below max_overlap = {guard:g} a (the overlap guard), "
                f"got {m.overlap_target!r}"
            )
        if m.contact_stiffness == "tuned" and not self.transient_strain > m.kn_start_strain:
            raise UserError(
                f"contact_stiffness tuned adapts kn from kn_start_strain = {m.kn_start_strain:g} to the "
                f"end of the transient: transient_strain must exceed it, got {self.transient_strain!r}"
            )

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def kn_of(model: ModelParameters, sigma: float) -> float:
    """Normal spring constant kn (F0/a) at imposed stress sigma (sigma0); for the tuned rule the
    value it starts adapting from (the scaled one)."""
    if model.contact_stiffness == "fixed":
        return model.kn
    if model.contact_stiffness in ("scaled", "tuned"):
        return model.kn_per_sigma * sigma
    raise ValueError(f"contact_stiffness must be one of {STIFFNESS_RULES}, got {model.contact_stiffness!r}")


def from_dict(d: dict) -> RunParameters:
    d = dict(d)
    model = ModelParameters(**d.pop("model", {}))
    integ = IntegratorParameters(**d.pop("integrator", {}))
    return RunParameters(model=model, integrator=integ, **d)
