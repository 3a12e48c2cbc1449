"""T_cl(rho) by bisection on a shared anneal, with productions as long as the label needs (md-bisect).

One job per (potential, density, seed replica), its LAMMPS runs in sequence:

1. **One anneal, restarts on a ladder.** Every run of the grid scheme anneals the same seed's
   positions and velocities from t_start down to its T at the same rate, so the runs of one seed
   share their anneal up to their T: a run at T is the common anneal's state when it passes T
   plus a production at T. The anneal is run once, down to the coldest coarse temperature,
   writing a restart every `ladder_step` of temperature; each production starts from the restart
   at its T (a fresh Nose-Hoover chain, as a grid run's production starts).
2. **Productions as long as the label needs.** A production runs in chunks of `block_steps`; after
   each chunk the label's two statistics per frame (the S(q) shell of the low-q pre-peak, the
   weight-average cluster size over the null's) are tested over blocks (`settle_test`). It ends
   early when both are decided (beyond their thresholds in both halves, not drifting toward them);
   otherwise at `max_steps` (the grid's production length, so the runs near T_cl are as long as a
   grid run), where a statistic that has not drifted is settled too. A run unsettled at its cap
   says so (attribute `settled` 0) and is never labelled (md-state).
3. **Bisection of the label's statistic.** The coarse temperatures are run first; T_cl lies between
   the two adjacent ones where the S(q) pre-peak falls through the classifier's threshold on
   heating (claim (g)'s definition), and that bracket is halved on the ladder until it is
   `resolution` wide. T_cl is the linear interpolation inside the final bracket, as claim (g)
   computes it from state.nc.

Writes one run file per production (the grid scheme's run file, plus the settle record) and a
boundary file: the bracket, T_cl, the order the temperatures were run in, and the CPU seconds of
every LAMMPS process. Everything is checked before LAMMPS starts.
"""

from __future__ import annotations

import json
import math
import resource
import shutil
import time
from pathlib import Path

import numpy as np

from forcespace.errors import UserError
from forcespace.io import check_writable, write_dataset
from forcespace.md.dataset import build_boundary_dataset, read_run
from forcespace.md.inputs import check_state, preamble, read_input_parameters
from forcespace.md.runner import run_lammps
from forcespace.md.state import DEFAULTS, choose_cutoff, clusters, poisson_null, structure_factor
from forcespace.md.trajectory import block_average, convert, read_dump
from forcespace.schema import default

#: settle-test and bisection defaults (schema md.bisect)
BISECT = {
    key: default(f"md.bisect.{key}")
    for key in ("ladder_step", "resolution", "block_steps", "min_steps", "max_steps", "settle_n_sigmas")
}


# ------------------------------------------------------------------ the settle test


class LabelSeries:
    """Per frame the two statistics a label rests on (md.state.classify), each with its threshold:
    S(q) in the shell of the low-q pre-peak (the shell where the frame-averaged S(q) peaks), and
    the weight-average cluster size over the null model's mean (left out where the null's clusters
    span the box: S(q) decides alone there). The cluster cutoff and the null are fixed by the
    frames of the first test (the classifier's rule on them); each frame is analysed once."""

    def __init__(self, box, attrs: dict, settings: dict | None = None):
        self.cfg = {**DEFAULTS, **(settings or {})}
        self.box, self.attrs = np.asarray(box, dtype=float), attrs
        self.s_q, self.n_w, self.cutoff, self.null = [], [], None, None

    def add(self, frames) -> dict:
        cfg, frames = self.cfg, np.asarray(frames, dtype=float)
        if self.cutoff is None:
            self.cutoff, _ = choose_cutoff(cfg["cutoff"], frames, self.box, self.attrs)
            self.null = poisson_null(frames.shape[1], self.box, self.cutoff, int(cfg["null_frames"]),
                                     int(cfg["null_seed"]))  # fmt: skip
        sizes = not self.null["null_spanning_fraction"] > cfg["spanning_threshold"]
        for pos in frames:
            self.s_q.append(structure_factor(pos, self.box, cfg["q_max"], cfg["q_bin"])[1])
            if sizes:
                n = np.sum(clusters(pos, self.box, self.cutoff)[1].astype(float) ** 2) / len(pos)
                self.n_w.append(n)
        s_q = np.array(self.s_q)
        shell = int(np.nanargmax(np.nanmean(s_q, axis=0)))
        out = {"s_q_peak": (s_q[:, shell], cfg["s_q_threshold"])}
        if sizes:
            out["size_ratio"] = (np.array(self.n_w) / self.null["null_weight_average_size"],
                                 cfg["size_ratio_threshold"])  # fmt: skip
        return out

    def pre_peak(self) -> tuple[float, float]:
        """The S(q) pre-peak of all frames and its block error, as md.state.analyse_frames computes
        it (the shell of the largest block-averaged S(q)): the bisection reads it without analysing
        the run a second time (md-state does, for the labels)."""
        s_q = np.array(self.s_q)
        pairs = [block_average(s_q[:, m], int(self.cfg["n_blocks"])) if np.all(np.isfinite(s_q[:, m]))
                 else (np.nan, np.nan) for m in range(s_q.shape[1])]  # fmt: skip
        m = int(np.nanargmax([x for x, _ in pairs]))
        return float(pairs[m][0]), float(pairs[m][1])


def settle_test(series, threshold: float, n_blocks: int, n_sigmas: float, at_cap: bool = False):
    """Has the label's statistic settled? From the means of the production's first and second half,
    each with the standard error of up to `n_blocks` blocks:

    - decided: both halves lie beyond the threshold on the same side by more than `n_sigmas` of
      their errors, and the second is not nearer to it by more than n_sigmas combined errors (a
      drift away, a coarsening cluster state, cannot change the label): the production may end;
    - otherwise the production runs on to its cap, where a statistic that has not drifted (halves
      within n_sigmas combined errors) is settled too: the classifier then labels it (marginal
      when it lies within its errors of the threshold), as it does a grid run of that length.

    Returns (settled, |difference| / combined error); a half shorter than n_blocks frames cannot be
    tested: (False, inf).

    series (F,): the statistic per production frame, in its units (both labelling statistics, S(q) and the
    size ratio, are dimensionless), as is `threshold`.
    """
    x = np.asarray(series, dtype=float)
    half = len(x) // 2
    if half < n_blocks:
        return False, math.inf
    (m1, e1), (m2, e2) = block_average(x[:half], n_blocks), block_average(x[-half:], n_blocks)
    err = math.hypot(e1, e2)
    z = abs(m2 - m1) / err if err > 0 else (0.0 if m1 == m2 else math.inf)
    side = np.sign(m1 - threshold)
    beyond = min(abs(m1 - threshold) / e1, abs(m2 - threshold) / e2) if e1 > 0 and e2 > 0 else math.inf
    decided = side == np.sign(m2 - threshold) != 0 and beyond > n_sigmas
    approaching = side * (m2 - m1) < -n_sigmas * err
    return bool((decided and not approaching) or (at_cap and z <= n_sigmas)), float(z)


# ------------------------------------------------------------------ LAMMPS inputs


def _setup(meta: dict, box: bool) -> str:
    """The preamble of in.lmp (box, pair table, neighbour list; the box but from a restart), then
    the 2D constraint, time step and thermo lines shared by the anneal and the productions."""
    dynamics = f"""\
fix             flat all enforce2d
timestep        $(v_tau*{meta["timestep"]:.10g})
thermo_style    custom step time temp pe ke etotal press
thermo_modify   norm yes flush yes
thermo          {meta["thermo_interval"]}
"""
    return preamble(meta, box) + dynamics


def anneal_input(meta: dict) -> str:
    """The common anneal of one seed: random positions, minimisation, velocities at t_start, the
    linear anneal to T_star at anneal_rate (all as in.lmp writes them), a restart every
    `ladder_steps` steps.

    `meta` as `inputs.build_inputs` records it (box (2,) in h*, t_start in eps_well, anneal_rate in
    eps_well/tau); returns the input's text.
    """
    t0, dt = meta["t_start"], meta["timestep"]
    return f"""\
# forcespace md-bisect: the common anneal of one seed replica (the protocol of {meta["potential"]})
variable        eps_well equal {meta["eps_well"]:.16g}
variable        tau equal {meta["tau"]:.16g}
variable        T_hi equal {t0:.10g}*v_eps_well
variable        T_lo equal v_T_star*v_eps_well
variable        anneal_steps equal round(({t0:.10g}-v_T_star)/(v_anneal_rate*{dt:.10g}))
{_setup(meta, box=True)}
create_atoms    1 random ${{N}} ${{seed}} NULL overlap {meta["overlap"]:.10g} maxtry 1000
variable        placed equal count(all)
if "${{placed}} != ${{N}}" then "print 'forcespace: ERROR: placed ${{placed}} of ${{N}} particles'" "quit 1"
minimize        1.0e-6 1.0e-8 1000 10000
reset_timestep  0
print           "forcespace: run N=${{N}} T_star=${{T_star}} seed=${{seed}} anneal_rate=${{anneal_rate}}"
velocity        all create ${{T_hi}} $(v_seed+1) dist gaussian mom yes rot no
print           "forcespace: stage anneal ${{anneal_steps}} steps from ${{T_hi}} to ${{T_lo}}"
fix             thermostat all nvt temp ${{T_hi}} ${{T_lo}} $(v_tau*{meta["tdamp"]:.10g})
restart         ${{ladder_steps}} ${{restart_dir}}/ladder.*.restart
run             ${{anneal_steps}}
print           "forcespace: done"
"""


def production_input(meta: dict) -> str:
    """One chunk of a production at T_star from a restart: the first chunk (first = 1) starts the
    production clock at 0 and a fresh thermostat, as a grid run's production does; later chunks
    continue the previous chunk's restart (positions, velocities, thermostat state).

    `meta` as `inputs.build_inputs` records it (box (2,) in h*, T_star in eps_well, timestep and tdamp in
    tau); returns the input's text.
    """
    return f"""\
# forcespace md-bisect: a chunk of the production at T_star (the protocol of {meta["potential"]})
variable        eps_well equal {meta["eps_well"]:.16g}
variable        tau equal {meta["tau"]:.16g}
variable        T_lo equal v_T_star*v_eps_well
read_restart    ${{restart_in}}
{_setup(meta, box=False)}
if "${{first}} == 1" then "reset_timestep 0"
print           "forcespace: run N=${{N}} T_star=${{T_star}} seed=${{seed}} anneal_rate=${{anneal_rate}}"
print           "forcespace: stage production ${{steps}} steps at ${{T_lo}}"
fix             production all nvt temp ${{T_lo}} ${{T_lo}} $(v_tau*{meta["tdamp"]:.10g})
dump            traj all custom {meta["dump_interval"]} ${{dump}} id x y
dump_modify     traj sort id format float %.10g
run             ${{steps}}
write_restart   ${{restart_out}}
print           "forcespace: done"
"""


# ------------------------------------------------------------------ the job


def ladder(t_start: float, coarse, ladder_step: float) -> np.ndarray:
    """Temperatures of the anneal's restarts, t_start - k ladder_step down to the coldest coarse
    temperature; every coarse temperature must lie on it (UserError naming the one that does not).

    t_start, coarse (k,) and ladder_step in eps_well; returns (rungs,) in eps_well, hot to cold.
    """
    k_max = (t_start - min(coarse)) / ladder_step
    for t in coarse:
        k = (t_start - t) / ladder_step
        if abs(k - round(k)) > 1e-6:
            raise UserError(
                f"md.bisect: coarse temperature {t:g} is not on the anneal's ladder t_start - k ladder_step "
                f"({t_start:g} - k {ladder_step:g})"
            )
    return np.round(t_start - ladder_step * np.arange(round(k_max) + 1), 10)


def bracket(temps, peaks, threshold: float):
    """The first pair of adjacent run temperatures where the pre-peak falls through the threshold on
    heating, (T_lo, T_hi), or None (no crossing); NaN peaks (not settled) are left out.

    temps (k,) in eps_well, peaks (k,) and threshold dimensionless (S(q)); the bracket in eps_well.
    """
    order = np.argsort(temps)
    t, p = np.asarray(temps, float)[order], np.asarray(peaks, float)[order] - threshold
    keep = np.isfinite(p)
    t, p = t[keep], p[keep]
    for k in range(len(t) - 1):
        if p[k] > 0 >= p[k + 1]:
            return float(t[k]), float(t[k + 1])
    return None


def interpolate_crossing(t_lo, p_lo, t_hi, p_hi, threshold: float) -> float:
    """T where the pre-peak, linear between the bracket's ends, equals the threshold.

    Scalars: temperatures in eps_well, pre-peaks and threshold dimensionless (one entry each of boundary.nc's
    (temperature,) variables); returns T in eps_well.
    """
    a, b = p_lo - threshold, p_hi - threshold
    return float(t_lo + (t_hi - t_lo) * a / (a - b))


def bisect(coarse, rungs, measure, threshold: float, resolution: float):
    """Bracket of T_cl and the refined temperatures: `measure(T)` (the S(q) pre-peak of a run at T,
    NaN when it did not settle) at every coarse temperature, hot to cold; then the bracket of the
    first crossing on heating (`bracket`) halved on the ladder `rungs` while wider than
    `resolution`. A refined run that does not settle ends the refinement (its bracket stands).

    coarse (k,) and rungs (m,) temperatures and resolution in eps_well, measure(T) dimensionless; returns the
    bracket (t_lo, t_hi) in eps_well or None, and the refined temperatures (eps_well).
    """
    peaks = {t: measure(t) for t in sorted(coarse, reverse=True)}
    found = bracket(list(peaks), list(peaks.values()), threshold)
    refined = []
    while found is not None and found[1] - found[0] > resolution + 1e-9:
        rungs = np.asarray(rungs, dtype=float)
        inside = rungs[(rungs > found[0] + 1e-9) & (rungs < found[1] - 1e-9)]
        if not inside.size:
            break
        mid = float(inside[np.argmin(np.abs(inside - 0.5 * sum(found)))])
        refined.append(mid)
        peaks[mid] = measure(mid)
        if not math.isfinite(peaks[mid]):
            break
        found = (found[0], mid) if peaks[mid] <= threshold else (mid, found[1])
    return found, refined


class Job:
    """One (potential, density, seed) job: its folder, LAMMPS calls and CPU accounting."""

    def __init__(
        self, input_file, table, work: Path, n: int, seed: int, lmp=None, threads: int = default("md.threads")
    ):
        self.meta = read_input_parameters(input_file)
        self.input_file, self.table, self.work = Path(input_file), Path(table), Path(work)
        self.n, self.seed, self.lmp, self.threads = n, seed, lmp, threads
        self.cpu = []  # (what, T, CPU seconds of the LAMMPS process)

    def lammps(self, text: str, name: str, variables: dict, what: str, temperature: float) -> Path:
        path = self.work / f"in.{name}.lmp"
        path.write_text(text)
        log = self.work / f"{name}.log"
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        variables = {"N": self.n, "seed": self.seed, "table": self.table, **variables}
        # LAMMPS runs in the work folder: every path it gets is absolute
        variables = {k: (Path(v).resolve() if isinstance(v, Path) else v) for k, v in variables.items()}
        run_lammps(path, log, variables, cwd=self.work, lmp=self.lmp, threads=self.threads)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        seconds = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        self.cpu.append((what, float(temperature), float(seconds)))
        return log

    def anneal(self, t_min: float, rate: float, ladder_step: float, tag: str) -> dict:
        """Run the common anneal to t_min; {T: restart path} of the ladder."""
        dt = float(self.meta["timestep"])
        steps = ladder_step / (rate * dt)
        if abs(steps - round(steps)) > 1e-6:
            raise UserError(
                f"md.bisect.ladder_step {ladder_step:g} is not a whole number of steps at anneal_rate "
                f"{rate:g} and timestep {dt:g} ({steps:g})"
            )
        restarts = self.work / f"restarts_{tag}"
        restarts.mkdir(parents=True, exist_ok=True)
        variables = {"T_star": f"{t_min:.10g}", "anneal_rate": f"{rate:.10g}",
                     "ladder_steps": round(steps), "restart_dir": restarts}  # fmt: skip
        log = self.lammps(anneal_input(self.meta), f"anneal_{tag}", variables, f"anneal {tag}", t_min)
        t0 = float(self.meta["t_start"])
        out = {}
        for path in restarts.glob("ladder.*.restart"):
            step = int(path.name.split(".")[1])
            out[round(t0 - rate * dt * step, 10)] = path
        return {"restarts": out, "log": log, "ladder_steps": round(steps)}

    def production(self, anneal: dict, t: float, rate: float, cfg: dict, settings: dict, out: Path, tag: str):
        """A production at t from the anneal's restart, chunk by chunk until settled or at its cap;
        writes the run file `out` and returns its S(q) pre-peak with its error, and settle record."""
        name = f"T{t:g}_{tag}"
        restart = anneal["restarts"].get(round(t, 10))
        if restart is None:
            raise UserError(f"md-bisect: no restart of the anneal at T* = {t:g}")
        chunks, dumps, logs, steps = [], [], [], 0
        record = {"settled": 0, "z": {}}
        attrs = {**self.meta, **{k: self.meta["fit_parameters"][k] for k in ("s", "h0", "A")}}
        seen, pending, statistics = set(), [], None
        while steps < cfg["max_steps"]:
            k = len(chunks)
            variables = {"T_star": f"{t:.10g}", "anneal_rate": f"{rate:.10g}", "first": int(k == 0),
                         "restart_in": restart if k == 0 else self.work / f"{name}.{k - 1}.restart",
                         "restart_out": self.work / f"{name}.{k}.restart", "steps": cfg["block_steps"],
                         "dump": self.work / f"{name}.{k}.dump"}  # fmt: skip
            text = production_input(self.meta)
            logs.append(self.lammps(text, f"{name}.{k}", variables, f"production {tag}", t))
            dumps.append(self.work / f"{name}.{k}.dump")
            chunks.append(k)
            steps += cfg["block_steps"]
            new = read_dump(dumps[-1])  # a chunk's first frame repeats the previous chunk's last
            fresh = [i for i, step in enumerate(new["step"]) if step not in seen]
            seen.update(int(x) for x in new["step"])
            pending.append(new["position"][fresh])
            if steps < cfg["min_steps"]:
                continue
            statistics = statistics or LabelSeries(new["box"], attrs, settings)
            series = statistics.add(np.concatenate(pending))
            pending = []
            blocks = settings.get("n_blocks", DEFAULTS["n_blocks"])
            cap = steps >= cfg["max_steps"]
            tests = {
                k: settle_test(x, thr, blocks, cfg["settle_n_sigmas"], cap) for k, (x, thr) in series.items()
            }
            record["z"] = {k: v[1] for k, v in tests.items()}
            if all(v[0] for v in tests.values()):
                record["settled"] = 1
                break
        dump, log = self.work / f"{name}.dump", self.work / f"{name}.lammps.log"
        _join_dumps(dumps, dump)
        _join_logs(
            anneal["log"], logs, t, rate, float(self.meta["t_start"]), float(self.meta["timestep"]), log
        )
        convert(dump, log, self.input_file, out)
        ds = read_run(out)
        ds.attrs.update(
            settled=record["settled"], production_steps_run=steps, settle_max_steps=cfg["max_steps"],
            settle_block_steps=cfg["block_steps"], settle_n_sigmas=cfg["settle_n_sigmas"],
            settle_z=json.dumps(record["z"]), scheme="bisect", lammps_threads=self.threads,
            cpu_seconds=float(sum(c for w, tt, c in self.cpu if w == f"production {tag}" and tt == t)),
        )  # fmt: skip
        write_dataset(ds, out)
        for path in [*dumps, dump, *logs, *self.work.glob(f"{name}.*.restart")]:
            path.unlink(missing_ok=True)
        shutil.copy(log, out.with_suffix(".lammps.log"))
        peak, err = statistics.pre_peak()
        return {"s_q_peak": peak, "s_q_peak_err": err}, record


def _join_dumps(dumps, out: Path) -> None:
    """One dump of the whole production, each frame once."""
    seen, lines = set(), []
    for path in dumps:
        text = Path(path).read_text().splitlines()
        k = 0
        while k < len(text):
            n = int(text[k + 3])
            step = int(text[k + 1])
            if step not in seen:
                seen.add(step)
                lines += text[k : k + 9 + n]
            k += 9 + n
    out.write_text("\n".join(lines) + "\n")


def _join_logs(anneal_log, chunk_logs, t: float, rate: float, t_start: float, dt: float, out: Path) -> None:
    """The log of one run as a grid run writes it: its run line, the common anneal's thermo up to
    the step where it passed t, then the production chunks' thermo (each step once)."""
    branch = round((t_start - t) / (rate * dt))
    lines = [f"forcespace: run N={{N}} T_star={t:.10g} seed={{seed}} anneal_rate={rate:.10g}"]
    run_line = next(x for x in Path(anneal_log).read_text().splitlines() if x.startswith("forcespace: run "))
    fields = dict(item.split("=") for item in run_line.split()[2:])
    lines[0] = lines[0].format(N=fields["N"], seed=fields["seed"])
    lines += _thermo(anneal_log, "anneal", lambda step: step <= branch)
    seen = set()
    for k, log in enumerate(chunk_logs):
        block = _thermo(log, "production", lambda step: step not in seen)
        lines += block if k == 0 else block[2:]  # later chunks: no stage line, no header
        seen.update(int(x.split()[0]) for x in block[2:] if x.strip() and x.split()[0].isdigit())
    lines += ["Loop time of 0 on 1 procs", "Total wall time: 0:00:00"]
    out.write_text("\n".join(lines) + "\n")


def _thermo(log, stage: str, keep) -> list[str]:
    """'forcespace: stage STAGE', the thermo header and the rows of `log` whose step passes `keep`."""
    out, reading = [], False
    for line in Path(log).read_text(errors="replace").splitlines():
        if line.startswith(f"forcespace: stage {stage}"):
            out.append(line)
        elif line.split()[:1] == ["Step"] and out and not reading:
            out.append(line)
            reading = True
        elif reading and line.startswith("Loop time"):
            reading = False
        elif reading:
            words = line.split()
            if words and words[0].isdigit() and keep(int(words[0])):
                out.append(line)
    return out


def run_bisect(input_file, table, out_dir, n: int, seed: int, coarse, settings: dict, cfg: dict,
               threshold: float, anneal_check_factor: float | None = None, lmp=None,
               threads: int = default("md.threads")) -> Path:  # fmt: skip
    """The md-bisect job (module docstring): run files T{T}.nc (and T{T}_slow_anneal.nc) and
    boundary.nc in out_dir; returns the boundary file's path.

    boundary.nc (docs/contracts.md "MD bisection: boundary.nc"): pre-peaks on (temperature,), temperatures
    in eps_well, as are `coarse` (k,).
    """
    cfg = {**BISECT, **(cfg or {})}
    meta = read_input_parameters(input_file)
    coarse = sorted(float(t) for t in coarse)
    if len(coarse) < 2:
        raise UserError(f"md.bisect needs at least two coarse temperatures to bracket T_cl, got {coarse}")
    for t in coarse:
        check_state(meta["box"], meta["t_start"], meta["fit_parameters"]["s"], n, t)
    for key in ("block_steps", "min_steps", "max_steps"):
        if not (isinstance(cfg[key], int) and cfg[key] >= 1 and cfg[key] % meta["dump_interval"] == 0):
            raise UserError(f"md.bisect.{key} must be a positive multiple of dump_interval, got {cfg[key]}")
    if not cfg["block_steps"] <= cfg["min_steps"] <= cfg["max_steps"]:
        raise UserError("md.bisect needs block_steps <= min_steps <= max_steps")
    if not cfg["resolution"] >= cfg["ladder_step"] > 0:
        raise UserError("md.bisect needs 0 < ladder_step <= resolution")
    if not Path(table).is_file():
        raise UserError(f"--table {str(table)!r} does not exist")
    rungs = ladder(float(meta["t_start"]), coarse, cfg["ladder_step"])
    out_dir = Path(out_dir)
    boundary_path = check_writable(out_dir / "boundary.nc")
    work = out_dir / "work"
    if work.exists():
        shutil.rmtree(work)
    work.mkdir(parents=True)
    job = Job(input_file, table, work, n, seed, lmp, threads)
    rate = float(meta["anneal_rate"])
    started = time.time()
    anneal = job.anneal(min(coarse), rate, cfg["ladder_step"], "main")
    runs = {}  # T -> (analysis, settle record)

    def produce(t):
        runs[t] = job.production(anneal, t, rate, cfg, settings, out_dir / f"T{t:g}.nc", "main")

    def peak(t):
        analysis, record = runs[t]
        return analysis["s_q_peak"] if record["settled"] else math.nan

    found, refined = bisect(coarse, rungs, lambda t: (produce(t), peak(t))[1], threshold, cfg["resolution"])
    slow = {}
    if anneal_check_factor is not None and found is not None:
        slow_anneal = job.anneal(min(coarse), rate * anneal_check_factor, cfg["ladder_step"], "slow")
        for t in found:
            slow[t] = job.production(
                slow_anneal,
                t,
                rate * anneal_check_factor,
                cfg,
                settings,
                out_dir / f"T{t:g}_slow_anneal.nc",
                "slow",
            )
    if found is not None:
        t_cl = interpolate_crossing(found[0], peak(found[0]), found[1], peak(found[1]), threshold)
    else:
        t_cl = math.nan
    ds = build_boundary_dataset(
        runs, slow, [*reversed(coarse), *refined], job.cpu, found, t_cl, n=n, seed=seed,
        threshold=threshold, threads=threads, wall_seconds=time.time() - started, meta=meta,
        parameters={"coarse": coarse, **cfg}, history=f"md-bisect {input_file}",
    )  # fmt: skip
    write_dataset(ds, boundary_path)
    shutil.rmtree(work)
    return boundary_path
