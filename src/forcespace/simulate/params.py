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

from forcespace import schema

#: parameter -> its config key: its one default and one range are the schema's
#: (workflow/schemas/config.schema.yaml); the others are the model's own, with their checks below
CONFIG_KEYS = {
    "lubrication_model": "simulate.lubrication_model",
    "repulsion_scaled": "simulate.repulsion_scaled",
    "contact_stiffness": "simulate.contact_stiffness",
    "kn_per_sigma": "simulate.kn_per_sigma",
    "overlap_target": "simulate.overlap_target",
    "overlap_production_strain": "simulate.overlap_production_strain",
    "overlap_tolerance": "simulate.overlap_tolerance",
    "kn": "simulate.kn",
    "kt_ratio": "simulate.kt_ratio",
    "mu": "simulate.mu",
    "method": "simulate.method",
    "disp_max": "simulate.disp_max",
    "tau_fraction": "simulate.tau_fraction",
    "solver": "simulate.solver",
    "jam_viscosity": "simulate.jam_viscosity",
    "blowup_overlap": "simulate.max_overlap",
    "n": "simulate.n_particles",
    "strain": "simulate.strain",
    "transient_strain": "simulate.transient_strain",
    "sample_interval": "simulate.sample_interval",
    "snapshot_interval": "simulate.snapshot_interval",
    "seed": "simulate.seed",
    "checkpoint_minutes": "simulate.checkpoint_minutes",
}


def _d(name: str, kind=None):
    """The schema's default of a parameter (as `kind`, the field's type)."""
    value = schema.default(CONFIG_KEYS[name])
    return value if kind is None else kind(value)


def _check_config_keys(obj, where: str | None) -> None:
    for f in dataclasses.fields(obj):
        if f.name not in CONFIG_KEYS:
            continue
        value, key = getattr(obj, f.name), CONFIG_KEYS[f.name]
        if value is None and "null" in schema.spec(key)["type"]:  # null: the key's documented default
            continue
        schema.check(key, value, f.name, where)


#: the contact stiffness rules, the schema's enum of simulate.contact_stiffness
STIFFNESS_RULES = tuple(schema.spec("simulate.contact_stiffness")["enum"])
METHODS = tuple(schema.spec("simulate.method")["enum"])
#: the normal spring rules and the weight of the step's end in their force (0 explicit, 1 backward
#: Euler, 1/2 trapezoidal)
NORMAL_WEIGHT = {"explicit": 0.0, "implicit": 1.0, "trapezoidal": 0.5}
NORMAL_SPRINGS = tuple(NORMAL_WEIGHT)


@dataclass
class ModelParameters:
    """The physical model. Defaults reproduce LF_DEM's 2D runs of the paper."""

    #: lubrication modes: "tangential" (squeeze + shear/pump, LF_DEM's) or "normal" (squeeze only)
    lubrication_model: str = _d("lubrication_model")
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
    repulsion_scaled: bool = _d("repulsion_scaled")
    #: normal spring constant kn (F0/a): "scaled" with the imposed stress, kn = kn_per_sigma *
    #: sigma/sigma0 (overlaps independent of the stress), "fixed", kn = `kn` at every stress
    #: (LF_DEM offers both; docs/contact_model.md compares them at phi = 0.80), or "tuned": from
    #: kn_per_sigma sigma, kn adapts during the transient so that the largest overlap approaches
    #: overlap_target, and is frozen for the production strain (the paper's rule; simulate.stiffness),
    #: or "lfdem": LF_DEM's own rule, which adapts kn for the whole run so that an exponential
    #: average of the largest overlap approaches overlap_target (simulate.stiffness.lfdem_adapted_kn)
    contact_stiffness: str = _d("contact_stiffness")
    kn_per_sigma: float = _d("kn_per_sigma", float)
    kn: float = _d("kn", float)
    #: the tuned rule's target of the production's largest overlap (a; the paper keeps overlaps
    #: below 0.03 a), the strain it starts adapting at (LF_DEM's start_adjust), the relaxation
    #: strain of kn (LF_DEM's memory_strain_k) and the trailing strain of the overlap statistics
    overlap_target: float = _d("overlap_target", float)
    kn_start_strain: float = 0.2
    kn_memory_strain: float = 0.02
    kn_window_strain: float = 0.6
    #: the production strain the target refers to (its number of 0.01-strain blocks); None: the
    #: run's own, strain - transient_strain. Set, the tuned kn does not depend on the run's strain,
    #: so a longer run continues the shorter one
    overlap_production_strain: float | None = _d("overlap_production_strain")
    #: a run whose production largest overlap exceeds (1 + overlap_tolerance) overlap_target is
    #: flagged (sim.nc `overlap_above_target`), whatever its stiffness rule
    overlap_tolerance: float = _d("overlap_tolerance", float)
    #: kt = kt_ratio * kn
    kt_ratio: float = _d("kt_ratio", float)
    #: Coulomb friction coefficient
    mu: float = _d("mu", float)
    #: radius ratio of the large particles (bidisperse, equal area fractions)
    size_ratio: float = 1.4

    def validate(self, where: str = "model") -> None:
        from forcespace.errors import UserError

        _check_config_keys(self, where)
        if self.rotation_stresslet not in ("YH", "YM"):
            raise UserError(
                f"{where}: rotation_stresslet must be 'YH' or 'YM', got {self.rotation_stresslet!r}"
            )
        for name in (
            "lub_regularization",
            "lub_max_gap",
            "repulsion_length",
            "size_ratio",
            "kn_memory_strain",
            "kn_window_strain",
        ):
            if not getattr(self, name) > 0:
                raise UserError(f"{where}: {name} must be > 0, got {getattr(self, name)!r}")
        if not self.kn_start_strain >= 0:
            raise UserError(f"{where}: kn_start_strain must be >= 0, got {self.kn_start_strain!r}")


@dataclass
class IntegratorParameters:
    """Time stepping and budgets."""

    #: "ab2" (default: backward-Euler tangential springs, second-order Adams-Bashforth positions),
    #: "implicit" (the same springs, Euler positions), "heun" (explicit second-order
    #: predictor-corrector) or "euler" (explicit, LF_DEM's scheme); docs/physics.md "Time stepping"
    method: str = _d("method")
    #: largest displacement per step (a) of any particle relative to the flow, of any contact
    #: point sliding, and of the flow itself over a gap (gammadot dt <= disp_max); the default's
    #: error and cost: benchmarks/README.md "Step error"
    disp_max: float = _d("disp_max", float)
    #: also limit the change of every interacting gap per step to this fraction of the gap plus
    #: the repulsion length, so that the stiff near-contact dynamics is resolved
    gap_fraction: float = 0.25
    #: the explicit normal springs' bound, dt <= tau_fraction tau_n (tau_n the stiffest contact's
    #: relaxation time); None: the method's, 0.5 for ab2 (half its stability bound), 1 for the
    #: others (benchmarks/README.md "Which bound sets the step")
    tau_fraction: float | None = _d("tau_fraction")
    #: the normal springs of the implicit methods: "explicit" (dt <= tau_fraction tau_n),
    #: "implicit" (backward Euler over the step, as the tangential ones) or "trapezoidal"; the last
    #: two have no tau_n bound unless tau_fraction is given, and near jamming they are less accurate
    #: at every step count measured (benchmarks/README.md "Implicit normal springs")
    normal_spring: str = "explicit"
    #: largest time step (1/gammadot0); bounds the step when everything stops (jamming)
    dt_max: float = 10.0
    #: Verlet skin of the neighbour list (a); the list is rebuilt when any pair may have moved this
    skin: float = 0.3
    #: linear solver: "auto" (CHOLMOD if importable, else SuperLU), "cholmod", "superlu"
    solver: str = _d("solver")
    #: jammed when the mean shear rate over the last `jam_window` slots, spanning at least
    #: `jam_time` (1/gammadot0), is below sigma / jam_viscosity; a slot is one step, or as many
    #: as it takes to span jam_time / jam_window; inf never stops a run as jammed
    jam_viscosity: float = _d("jam_viscosity", float)
    jam_window: int = 2000
    jam_time: float = 100.0
    #: step budget (None = none); a run stopped by it is truncated, never jammed
    max_steps: int | None = None
    #: an error when any overlap exceeds this (a): with soft contacts a limit of the model (the
    #: paper keeps overlaps below 0.03 a), with stiff ones a sign of a numerical blow-up
    blowup_overlap: float = _d("blowup_overlap", float)

    def validate(self, where: str = "integrator") -> None:
        from forcespace.errors import UserError

        _check_config_keys(self, where)
        for name in ("gap_fraction", "dt_max", "skin", "jam_time"):
            if not getattr(self, name) > 0:
                raise UserError(f"{where}: {name} must be > 0, got {getattr(self, name)!r}")
        if self.normal_spring not in NORMAL_SPRINGS:
            raise UserError(
                f"{where}: normal_spring must be one of {NORMAL_SPRINGS}, got {self.normal_spring!r}"
            )
        if self.normal_spring != "explicit" and self.method not in ("implicit", "ab2"):
            raise UserError(
                f"{where}: normal_spring {self.normal_spring!r} needs an implicit method "
                f"(implicit, ab2), got {self.method!r}"
            )
        if self.max_steps is not None and not self.max_steps > 0:
            raise UserError(
                f"{where}: max_steps must be > 0 (or unset for no budget), got {self.max_steps!r}"
            )


def check_overlap_guard(contact_stiffness: str, overlap_target: float, max_overlap: float, where="") -> None:
    """A tuned or LF_DEM stiffness aims the largest overlap at overlap_target (a), which must lie
    below the guard max_overlap that stops a run first; the workflow checks it when it reads the
    config, a run when it starts."""
    from forcespace.errors import UserError

    if contact_stiffness in ("tuned", "lfdem") and not 0 < overlap_target < max_overlap:
        raise UserError(
            f"{where}overlap_target must be > 0 and below max_overlap = {max_overlap:g} a (the overlap "
            f"guard), got {overlap_target!r}"
        )


@dataclass
class RunParameters:
    """One state point and its output schedule."""

    phi: float = 0.78
    sigma: float = 2.0
    n: int = _d("n", int)
    strain: float = _d("strain", float)
    transient_strain: float = _d("transient_strain", float)
    sample_interval: float = _d("sample_interval", float)
    snapshot_interval: float = _d("snapshot_interval", float)
    seed: int = _d("seed", int)
    #: wall-time safety net (None = none; the workflow's is simulate.max_wall_minutes); a run
    #: stopped by it is truncated, never jammed
    max_wall_minutes: float | None = None
    checkpoint_minutes: float = _d("checkpoint_minutes", float)
    model: ModelParameters = field(default_factory=ModelParameters)
    integrator: IntegratorParameters = field(default_factory=IntegratorParameters)

    def validate(self) -> None:
        from forcespace.errors import UserError

        if not 0 < self.phi < 0.9:
            raise UserError(f"phi must be in (0, 0.9), got {self.phi!r}")
        if not self.sigma > 0:
            raise UserError(f"sigma must be > 0, got {self.sigma!r}")
        _check_config_keys(self, None)
        if self.max_wall_minutes is not None and not self.max_wall_minutes > 0:
            raise UserError(
                f"max_wall_minutes must be > 0 (or unset for no budget), got {self.max_wall_minutes!r}"
            )
        self.model.validate()
        self.integrator.validate()
        m = self.model
        check_overlap_guard(m.contact_stiffness, m.overlap_target, self.integrator.blowup_overlap)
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
    if model.contact_stiffness in ("scaled", "tuned", "lfdem"):
        return model.kn_per_sigma * sigma
    raise ValueError(f"contact_stiffness must be one of {STIFFNESS_RULES}, got {model.contact_stiffness!r}")


def from_dict(d: dict) -> RunParameters:
    """The RunParameters of a parameters mapping (a sim.nc's `parameters` attribute, docs/contracts.md
    "sim.nc"), its model and integrator sections included."""
    d = dict(d)
    model = ModelParameters(**d.pop("model", {}))
    integ = IntegratorParameters(**d.pop("integrator", {}))
    return RunParameters(model=model, integrator=integ, **d)
