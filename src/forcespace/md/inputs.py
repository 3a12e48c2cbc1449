"""Write a LAMMPS input (in.lmp) and pair table (pair.table) from a fitted potential.nc.

The input runs with the stock `lmp` binary alone: `units lj`, `dimension 2`, a periodic box,
random positions (seeded, then an energy minimisation removes close pairs), Maxwell-Boltzmann
velocities at T_start, a linear anneal with `fix nvt` to the target T, a production run at T with
dumps of positions, `fix enforce2d` throughout. Lengths are h*, energies those of V* (mass 1);
temperatures are given in units of the well depth eps_well = -min V (so T* = 1 is kT = eps_well)
and times in tau = s sqrt(m / eps_well), so every potential runs the same protocol.

    lmp -in in.lmp -var N 2000 -var T_star 0.5 -var table pair.table -var dump traj.dump
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from forcespace import fitstatus
from forcespace.errors import ContractError, UserError
from forcespace.io import check_writable
from forcespace.md.table import linear_interpolation_bound, tabulate, write_table
from forcespace.potential.dataset import read_potential
from forcespace.potential.model import MODEL
from forcespace.schema import knob

TABLE_KEYWORD = "FORCESPACE"
#: random insertion keeps centres this far apart (in s) before the minimisation
OVERLAP = 0.8
#: random sequential adsorption of disks jams at area fraction 0.547; stay well below it
RSA_LIMIT = 0.45
#: fit statuses simulated by default: all with finite values; claim (g) reads the status recorded in
#: state.nc (an at_bound potential is not used there), so the default run's MD still runs
FIT_STATUSES = (fitstatus.OK, fitstatus.AT_BOUND, fitstatus.UNRESOLVED)


@dataclass
class MDParameters:
    """Every parameter of the LAMMPS input. Lengths in h*, T in eps_well, times in tau.

    The input is the protocol of every run of one potential; a run's N and T* are given to LAMMPS
    (`-var N`, `-var T_star`; md-run checks them, `check_state`). `n_particles` and `temperatures`
    are for a run by hand: given, they are checked here and their first values become the
    input's defaults of N and T*; None (the workflow, whose grid is not part of the input) writes
    no default, so every run gives both."""

    box: tuple[float, float] = knob("md.box")
    n_particles: list[int] | None = None
    temperatures: list[float] | None = None
    t_start: float = knob("md.t_start")
    anneal_rate: float = knob("md.anneal_rate")
    production_steps: int = knob("md.production_steps")
    timestep: float = knob("md.timestep")
    tdamp: float = knob("md.tdamp")
    dump_interval: int = knob("md.dump_interval")
    thermo_interval: int = knob("md.thermo_interval")
    seed: int = 1
    cutoff: float | str = knob("md.cutoff")
    cutoff_tail: float = knob("md.cutoff_tail")
    table_points: int = knob("md.table_points")
    table_r_min: float = knob("md.table_r_min")
    table_spacing: str = knob("md.table_spacing")
    skin: float = knob("md.skin")
    fit_statuses: tuple = FIT_STATUSES


def simulated_fit(ds, path, statuses=FIT_STATUSES) -> dict:
    """The fit parameters (eps, s, A, h0, w) and attributes of potential.nc `ds` (read by
    `forcespace.potential.dataset.read_potential`, its contract) that md simulates; a fit whose
    status is not one of `statuses` is refused by name (a failed fit has no values to simulate).

    params holds eps and A in units of V* and s, h0 and w in h* (docs/contracts.md "potential.nc").
    """
    status = str(ds.attrs.get("fit_status", fitstatus.OK))
    if status not in statuses:
        reason = str(ds.attrs.get("fit_status_reason", ""))
        message = (
            f"fit_status is {status!r}{' (' + reason + ')' if reason else ''}, not one of md.fit_statuses "
            f"{list(statuses)}; nothing to simulate"
        )
        raise ContractError(path, "fit_status", message)
    well_only = str(ds.attrs.get("fit_model", MODEL.full)) == MODEL.well  # A = 0; h0, w undefined (NaN)
    values = ds["fit_parameters"].values
    params = {str(p): float(v) for p, v in zip(ds["parameter"].values, values, strict=True)}
    for p in ("s",) if well_only else ("s", "w"):
        if not params[p] > 0:
            raise ContractError(path, "fit_parameters", f"{p} = {params[p]} must be > 0")
    if well_only and params["A"] != 0:
        raise ContractError(path, "fit_parameters", f"A = {params['A']} in the well-only model (must be 0)")
    return {
        "params": params,
        "phi": ds.attrs.get("phi"),
        "sigma": ds.attrs.get("sigma"),
        "path": str(path),
        "fit_status": status,
        "fit_model": MODEL.well if well_only else MODEL.full,
    }


def tail_cutoff(params: dict, r_well: float, depth: float, tail: float) -> float:
    """The potential's range: the smallest r beyond the well where |V| stays below `tail` times the
    well depth for good (the LJ tail, and the bump beyond it when there is one), on a grid of
    spacing s / 1000 out to where the LJ tail alone is 1e-3 of that bound.

    params (eps, A in units of V*; s, h0, w in h*), r_well in h*, depth in units of V*, tail dimensionless;
    returns the range in h* (the grid r (k,) in h*).
    """
    s = params["s"]
    r_far = s * (4.0 * abs(params["eps"]) / (1e-3 * tail * depth)) ** (1 / 6)
    if params["A"] != 0:
        r_far = max(r_far, params["h0"] + 10.0 * params["w"])
    r = np.arange(r_well, r_far + s / 1000, s / 1000)
    above = np.nonzero(np.abs(MODEL.V(r, **params)) > tail * depth)[0]
    return float(r[min(above[-1] + 1, len(r) - 1)]) if above.size else float(r_well)


def well(params: dict, r_lo: float, r_hi: float) -> tuple[float, float]:
    """Position and depth (-min V) of the deepest minimum of V in [r_lo, r_hi].

    Grid search, then the root of F = -dV/dr between the neighbouring grid points (a minimum at
    an end of the range is returned as is).

    params (eps, A in units of V*; s, h0, w in h*), r_lo and r_hi in h*; returns the position in h* and the
    depth eps_well in units of V* (the grid (k,) spans [r_lo, r_hi]).
    """
    r = np.linspace(r_lo, r_hi, 20001)
    v = MODEL.V(r, **params)
    k = int(np.argmin(v))
    lo, hi = r[max(k - 1, 0)], r[min(k + 1, len(r) - 1)]

    def force(x):
        return float(MODEL.force(x, **params))

    x = brentq(force, lo, hi, xtol=1e-14) if force(lo) * force(hi) < 0 else float(r[k])
    return float(x), float(-MODEL.V(x, **params))


def check_state(box, t_start: float, s: float, n: int | None = None, t: float | None = None) -> None:
    """Refuse a run's N or T* that breaks the protocol of its input (UserError): T* outside
    (0, t_start], or more particles than the random insertion at distance OVERLAP s places in the box.

    box (2,) and s in h*, t_start and t in eps_well, n a count.
    """
    if t is not None and not 0 < t <= t_start:
        raise UserError(f"md temperature {t} must lie in (0, t_start = {t_start}] (units of eps_well)")
    if n is not None:
        packing = n * math.pi * (OVERLAP * s / 2) ** 2 / (box[0] * box[1])
        if not (n >= 2 and packing < RSA_LIMIT):
            raise UserError(
                f"md n_particles {n}: random insertion at distance {OVERLAP}s = {OVERLAP * s:.3g} fills "
                f"{packing:.2f} of the box (must be < {RSA_LIMIT})"
            )


def check_parameters(p: MDParameters, s: float) -> None:
    """Refuse parameter sets LAMMPS would reject or that break the protocol (UserError).

    p's box (2,) and cutoff in h*, temperatures in eps_well, times in tau; s in h*.
    """
    lx, ly = p.box
    if not (lx > 0 and ly > 0):
        raise UserError(f"md box must be positive, got {p.box}")
    if min(lx, ly) <= 2 * (p.cutoff + p.skin):
        raise UserError(f"md box {p.box} must exceed twice cutoff + skin = {2 * (p.cutoff + p.skin):g} h*")
    for t in p.temperatures or ():
        check_state(p.box, p.t_start, s, t=t)
    for n in p.n_particles or ():
        check_state(p.box, p.t_start, s, n=n)
    for name in ("anneal_rate", "timestep", "tdamp", "cutoff", "table_r_min"):
        if not getattr(p, name) > 0:
            raise UserError(f"md {name} must be > 0, got {getattr(p, name)}")
    for name in ("production_steps", "dump_interval", "thermo_interval", "table_points"):
        if not getattr(p, name) >= 1:
            raise UserError(f"md {name} must be >= 1, got {getattr(p, name)}")
    if p.production_steps % p.dump_interval:
        raise UserError(
            f"md production_steps {p.production_steps} must be a multiple of dump_interval {p.dump_interval}"
        )


def build_inputs(potential_path, out_dir, p: MDParameters) -> tuple[Path, Path]:
    """Write `in.lmp` and `pair.table` into out_dir; returns both paths. Everything is checked
    (fit status, well, cutoff, box) before a file is written.

    The files (docs/contracts.md "LAMMPS inputs"): pair.table with radii (n,) in h* and energies in units of
    V*, in.lmp with box (2,) in h*, T in eps_well, times in tau.
    """
    pot = simulated_fit(read_potential(potential_path), potential_path, p.fit_statuses)
    params = pot["params"]
    s = params["s"]
    r_min = p.table_r_min * s
    auto = p.cutoff == "auto"
    if not auto and not _is_float(p.cutoff):
        raise UserError(f"md cutoff must be a number (h*) or 'auto', got {p.cutoff!r}")
    # the well is searched up to the given cutoff, or (auto) past the LJ well and the bump
    bump_end = params["h0"] + 5.0 * params["w"] if params["A"] else 0.0
    r_search = max(3.0 * s, bump_end) if auto else float(p.cutoff)
    if not r_min < r_search:
        raise UserError(f"md table_r_min * s = {r_min:g} must be below the cutoff {r_search:g}")
    r_well, depth = well(params, r_min, r_search)
    at_edge = r_well <= r_min * (1 + 1e-9) or r_well >= r_search * (1 - 1e-9)
    v_search = float(MODEL.V(np.array([r_search]), **params)[0])
    if not params["eps"] > 0 or not depth - max(v_search, 0.0) > 0 or at_edge:
        raise ContractError(
            potential_path, "fit_parameters",
            f"no attractive well: min V = {-depth:.4g} at h = {r_well:.4g} "
            f"within [{r_min:.4g}, {r_search:g}] "
            f"({', '.join(f'{k}={v:.4g}' for k, v in params.items())})",
        )  # fmt: skip
    if auto:
        if not 0 < p.cutoff_tail < 1:
            raise UserError(f"md cutoff_tail must lie in (0, 1) (of the well depth), got {p.cutoff_tail}")
        # up to the next 1e-3 h*: the table's last radius is then the cutoff LAMMPS reads as written
        cutoff = math.ceil(tail_cutoff(params, r_well, depth, p.cutoff_tail) * 1000) / 1000
        rule = f"auto: |V| <= {p.cutoff_tail:g} eps_well beyond it"
    else:
        cutoff, rule = float(p.cutoff), "fixed"
    p = replace(p, cutoff=cutoff)
    check_parameters(p, s)
    v_cut, f_cut = (float(a[0]) for a in MODEL.energy_force(np.array([p.cutoff]), **params))
    out_dir = Path(out_dir)
    table_path = check_writable(out_dir / "pair.table")
    in_path = check_writable(out_dir / "in.lmp")
    r, e, f = tabulate(
        lambda x: MODEL.energy_force(x, **params), r_min, p.cutoff, p.table_points, p.table_spacing
    )
    tau = s * math.sqrt(1.0 / depth)
    # LAMMPS's own interpolation error over the pairs a run visits: from the wall where V is 10
    # t_start above the well bottom out to the cutoff, in units of the well depth
    r_pairs = np.linspace(r_min, p.cutoff, 2000)
    r_pairs = r_pairs[MODEL.V(r_pairs, **params) <= -depth + 10 * p.t_start * depth]
    e_err, _ = linear_interpolation_bound(
        lambda x: MODEL.energy_force(x, **params), r_pairs, r_min, p.cutoff, p.table_points
    )
    meta = {
        "potential": pot["path"], "phi": pot["phi"], "sigma": pot["sigma"], "fit_parameters": params,
        "potential_fit_status": pot["fit_status"], "potential_fit_model": pot["fit_model"],
        "eps_well": depth, "r_well": r_well, "tau": tau, "table_keyword": TABLE_KEYWORD,
        "table_r_min": r_min, "overlap": OVERLAP * s, "energy_shift": v_cut,
        "force_at_cutoff": f_cut, "cutoff_rule": rule,
        "table_energy_error": float(e_err.max() / depth), **asdict(p),
    }  # fmt: skip
    comments = (
        f"forcespace pair table: {'LJ well-only' if pot['fit_model'] == MODEL.well else 'LJ + Gauss'} fit of "
        f"{pot['path']} (phi={pot['phi']}, sigma={pot['sigma']}; fit_status {pot['fit_status']})\n"
        f"V(h) = {MODEL.formula}; "
        + ", ".join(f"{k}={v:.10g}" for k, v in params.items())
        + f"\nlengths h*, energies V; cut at {p.cutoff:g} and shifted by -V(cutoff) = {-v_cut:.6g}; "
        f"force at cutoff (not shifted) {f_cut:.6g}\n"
        f"{p.table_points} points linear in {p.table_spacing}, r_min = {r_min:.6g}; well depth {depth:.6g} "
        f"at r = {r_well:.6g}"
    )
    write_table(table_path, TABLE_KEYWORD, r, e, f, p.table_spacing, comments)
    text = render_input(meta, p)
    tmp = in_path.with_name(f".{in_path.name}.tmp")
    tmp.write_text(text)
    tmp.replace(in_path)
    return in_path, table_path


def preamble(meta: dict, box: bool = True) -> str:
    """The box (unless `box` is False: a restart brings its own) and the pair table with its
    neighbour list, as every LAMMPS input of one potential starts: in.lmp and md-bisect's anneal
    and productions. `meta` is the input's parameter record (build_inputs).

    `meta`'s box (2,) and the table cutoff and skin are in h*; returns the input's text.
    """
    lx, ly = meta["box"]
    cell = f"""\
units           lj
dimension       2
atom_style      atomic
boundary        p p p
region          box block 0 {lx:.10g} 0 {ly:.10g} -0.5 0.5
create_box      1 box
mass            1 1.0
"""
    pair = f"""\
pair_style      table linear {meta["table_points"]}
pair_coeff      1 1 ${{table}} {meta["table_keyword"]} {meta["cutoff"]:.10g}
neighbor        {meta["skin"]:.10g} bin
neigh_modify    every 1 delay 0 check yes
"""
    return (cell if box else "") + pair


def render_input(meta: dict, p: MDParameters) -> str:
    """The in.lmp text of the parameter record `meta` (`build_inputs`) and `p` (`MDParameters`): box (2,)
    in h*, T* and t_start in eps_well, timestep and tdamp in tau."""
    defaults = (
        f"variable        N index {p.n_particles[0]}\n" if p.n_particles else "",
        f"variable        T_star index {p.temperatures[0]:.10g}\n" if p.temperatures else "",
    )
    return f"""\
# forcespace lammps-input: NVT force-space MD with the effective potential of {meta["potential"]}
# Units lj: lengths h*, energies V* (mass 1); T_star and t_start in units of the well depth
# eps_well = {meta["eps_well"]:.10g}; times in tau = s sqrt(m/eps_well) = {meta["tau"]:.10g}.
# Run: lmp -in in.lmp -var N 2000 -var T_star 0.5 -var table pair.table -var dump traj.dump
# (also -var seed, -var anneal_rate (eps_well/tau), -var production_steps)
# forcespace-parameters: {json.dumps(meta, sort_keys=True)}

{defaults[0]}{defaults[1]}variable        seed index {p.seed}
variable        table index pair.table
variable        dump index traj.dump
variable        eps_well equal {meta["eps_well"]:.16g}
variable        tau equal {meta["tau"]:.16g}
variable        T_hi equal {p.t_start:.10g}*v_eps_well
variable        T_lo equal v_T_star*v_eps_well
variable        anneal_rate index {p.anneal_rate:.10g}
variable        production_steps index {p.production_steps}
variable        anneal_steps equal round(({p.t_start:.10g}-v_T_star)/(v_anneal_rate*{p.timestep:.10g}))

{preamble(meta)}
create_atoms    1 random ${{N}} ${{seed}} NULL overlap {meta["overlap"]:.10g} maxtry 1000
variable        placed equal count(all)
if "${{placed}} != ${{N}}" then "print 'forcespace: ERROR: placed ${{placed}} of ${{N}} particles'" "quit 1"
fix             flat all enforce2d
minimize        1.0e-6 1.0e-8 1000 10000
reset_timestep  0

print           "forcespace: run N=${{N}} T_star=${{T_star}} seed=${{seed}} anneal_rate=${{anneal_rate}}"
velocity        all create ${{T_hi}} $(v_seed+1) dist gaussian mom yes rot no
timestep        $(v_tau*{p.timestep:.10g})
thermo_style    custom step time temp pe ke etotal press
thermo_modify   norm yes flush yes
thermo          {p.thermo_interval}

print           "forcespace: stage anneal ${{anneal_steps}} steps from ${{T_hi}} to ${{T_lo}}"
fix             thermostat all nvt temp ${{T_hi}} ${{T_lo}} $(v_tau*{p.tdamp:.10g})
run             ${{anneal_steps}}
unfix           thermostat

# production steps (and times) count from 0, so frames fall on multiples of the dump interval
reset_timestep  0
print           "forcespace: stage production ${{production_steps}} steps at ${{T_lo}}"
fix             thermostat all nvt temp ${{T_lo}} ${{T_lo}} $(v_tau*{p.tdamp:.10g})
dump            traj all custom {p.dump_interval} ${{dump}} id x y
dump_modify     traj sort id format float %.10g
run             ${{production_steps}}
print           "forcespace: done"
"""


def _is_float(x) -> bool:
    try:
        float(x)
    except (TypeError, ValueError):
        return False
    return not isinstance(x, bool)


def read_input_parameters(path) -> dict:
    """The `forcespace-parameters` JSON line of an in.lmp written by `build_inputs`.

    The record of `build_inputs`: box (2,) and lengths in h*, eps_well in units of V*, tau, temperatures in
    eps_well.
    """
    path = Path(path)
    if not path.exists():
        raise ContractError(path, None, "LAMMPS input does not exist")
    for line in path.read_text().splitlines():
        if line.startswith("# forcespace-parameters:"):
            return json.loads(line.split(":", 1)[1])
    raise ContractError(path, "forcespace-parameters", "header line is missing (not written by lammps-input)")
