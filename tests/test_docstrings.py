"""Every public function says what its arrays are: its docstring gives their shapes and units, or
names the file contract (docs/contracts.md) that gives them for a dataset. Checked for the stage
packages listed in DOCUMENTED (TOP_LEVEL standing for the modules of forcespace outside its stage
packages): every package, which a test holds, so a new package comes with its docstrings;
`lacking` names the functions that fail.

A function that takes and returns no array (numpy, xarray) has no shape to give: it is listed in
NO_ARRAYS, each entry reviewed from its code. Of it the rule asks a docstring, and, when it is in
QUANTITIES (it takes or returns a physical quantity, a scalar), that quantity's unit ("dimensionless"
included) or a contract; a function that carries none (a path finder, a CLI runner, a verdict of
labels) needs no unit."""

import importlib
import inspect
import pkgutil
import re

import pytest

#: the modules of forcespace outside its stage packages (forcespace.io, schema, ...), as one "package"
TOP_LEVEL = "forcespace"
#: the stage packages (forcespace.simulate, ..., forcespace.store)
STAGE_PACKAGES = tuple(
    f"{TOP_LEVEL}.{m.name}"
    for m in pkgutil.iter_modules(importlib.import_module(TOP_LEVEL).__path__)
    if m.ispkg
)
#: the packages whose every public function passes (more join as their docstrings are completed)
DOCUMENTED = (
    "forcespace.tiling",
    "forcespace.clusters",
    "forcespace.rheology",
    "forcespace.potential",
    "forcespace.md",
    "forcespace.simulate",
    "forcespace.store",
    "forcespace.claims",
    TOP_LEVEL,
)
#: public functions that take and return no array but carry a physical quantity (a scalar):
#: no shape to give, the quantity's unit
QUANTITIES = frozenset(
    {
        "forcespace.claims.claim_potential.shoulder_window",
        "forcespace.claims.curves.half_run_error",
        "forcespace.claims.seeds.combine_part",
        "forcespace.claims.seeds.settings_of",
        "forcespace.claims.states.label",
        "forcespace.claims.states.near",
        "forcespace.claims.states.phi_missing",
        "forcespace.claims.states.sigmas_at",
        "forcespace.claims.statistics.relative_difference",
        "forcespace.claims.statistics.relative_slope",
        "forcespace.claims.verdict.bounded",
        "forcespace.claims.verdict.decide",
        "forcespace.claims.verdict.family_interval",
        "forcespace.claims.verdict.family_sigmas",
        "forcespace.claims.verdict.interval",
        "forcespace.claims.verdict.strain_factor",
        "forcespace.claims.verdict.tested",
        "forcespace.simulate.checkpoint.checkpoint_strain",
        "forcespace.simulate.cli.params_from_args",
        "forcespace.simulate.params.check_overlap_guard",
        "forcespace.simulate.params.from_dict",
        "forcespace.simulate.params.kn_of",
        "forcespace.simulate.stiffness.overlap_above_target",
        "forcespace.simulate.stiffness.production_values",
        "forcespace.simulate.stiffness.tuning",
        "forcespace.statepoint.state_key",
        "forcespace.store.export.runs_of",
        "forcespace.store.fingerprint.reference_parameters",
        "forcespace.units.height_scale",
    }
)
#: public functions that take and return no array and carry no physical quantity (read from
#: their code): a docstring, no shape or unit
NO_QUANTITY = frozenset(
    {
        "forcespace.claims.cli.run_claims",
        "forcespace.claims.cli.run_claims_seeds",
        "forcespace.claims.paper.statements",
        "forcespace.claims.report.claim_verdicts",
        "forcespace.claims.report.html_table",
        "forcespace.claims.report.markdown",
        "forcespace.claims.seeds.markdown",
        "forcespace.claims.seeds.side_by_side",
        "forcespace.claims.seeds.statistics_of",
        "forcespace.claims.states.grid_text",
        "forcespace.claims.verdict.combine",
        "forcespace.claims.verdict.format_value",
        "forcespace.claims.verdict.unresolved",
        "forcespace.cli.command_parser",
        "forcespace.cli.main",
        "forcespace.cli.summary",
        "forcespace.compare.compare_files",
        "forcespace.compare.compare_trees",
        "forcespace.compare.run_compare",
        "forcespace.configcheck.check_layers",
        "forcespace.configcheck.run",
        "forcespace.configdoc.readme_section",
        "forcespace.configdoc.render",
        "forcespace.configdoc.update_readme",
        "forcespace.cost.job_cpu",
        "forcespace.cost.md_runs",
        "forcespace.io.atomic_path",
        "forcespace.io.check_writable",
        "forcespace.io.command_line",
        "forcespace.io.global_attrs",
        "forcespace.io.is_placeholder",
        "forcespace.io.write_text",
        "forcespace.md.runner.find_lmp",
        "forcespace.md.runner.lammps_env",
        "forcespace.md.runner.tail",
        "forcespace.plotstyle.apply_style",
        "forcespace.plotstyle.axes",
        "forcespace.plotstyle.figure",
        "forcespace.plotstyle.figure_paths",
        "forcespace.plotstyle.save",
        "forcespace.schema.bounds_text",
        "forcespace.schema.check",
        "forcespace.schema.config",
        "forcespace.schema.default",
        "forcespace.schema.default_grid",
        "forcespace.schema.default_text",
        "forcespace.schema.knob",
        "forcespace.schema.load_yaml",
        "forcespace.schema.range_text",
        "forcespace.schema.spec",
        "forcespace.schema.spec_sections",
        "forcespace.simulate.initial_file.adopt_model",
        "forcespace.simulate.initial_file.explicit_options",
        "forcespace.simulate.lfdem.files.read_lines",
        "forcespace.simulate.lfdem.files.read_parameter_file",
        "forcespace.simulate.solver.cholmod_available",
        "forcespace.simulate.solver.optimised_blas",
        "forcespace.simulate.solver.resolve_solver",
        "forcespace.store.cli.run_export",
        "forcespace.store.cli.run_import",
        "forcespace.store.cli.run_size",
        "forcespace.store.export.commit_of",
        "forcespace.store.export.export_study",
        "forcespace.store.export.figure_md_inputs",
        "forcespace.store.export.figure_snapshots",
        "forcespace.store.export.figure_kept",
        "forcespace.store.export.drawable",
        "forcespace.store.export.run_outcome",
        "forcespace.store.export.md_kind",
        "forcespace.store.export.md_replicas_done",
        "forcespace.store.export.rebuilt_command",
        "forcespace.store.export.step_up_starts",
        "forcespace.store.fingerprint.numerics_parameters",
        "forcespace.store.fingerprint.simulator_fingerprint",
        "forcespace.store.importing.check_fingerprints",
        "forcespace.store.importing.date_directories",
        "forcespace.store.importing.import_study",
        "forcespace.store.importing.placeholder",
        "forcespace.store.importing.rebuild",
        "forcespace.store.importing.rejoin",
        "forcespace.store.layout.joined_from",
        "forcespace.store.layout.kind_of",
        "forcespace.store.layout.losses",
        "forcespace.store.layout.read_index",
        "forcespace.store.layout.run_key",
        "forcespace.store.layout.store_size",
        "forcespace.store.layout.write_index",
        "forcespace.store.packing.packed_files",
        "forcespace.store.packing.unpack",
        "forcespace.store.records.read_record",
        "forcespace.store.records.record_path",
        "forcespace.store.records.write_record",
        "forcespace.store.segments.segment_attrs",
        "forcespace.store.stopping.drain",
        "forcespace.store.stopping.is_simulate",
        "forcespace.store.stopping.is_snakemake",
        "forcespace.store.stopping.processes_below",
        "forcespace.store.stopping.stop_study",
    }
)
#: every public function that takes and returns no array
NO_ARRAYS = QUANTITIES | NO_QUANTITY
#: an array shape: (M, 2), (N,), (2, 2), (snapshot, vertex)
SHAPE = re.compile(r"\(\w+(?:, ?\w+)+\)|\(\w+,\)")
#: a unit of the house (docs/physics.md "Units"): lengths in a, forces in F0, stresses in sigma0,
#: heights in h*, times in 1/gammadot0; in force-space MD (docs/physics.md "Force-space MD")
#: temperatures and energies in eps_well and times in tau; or a quantity said to have none
UNIT = re.compile(
    r"\bF0\b|sigma0|\bh\*|\(a\)|\ba\b[;,.)]|\bin a\b|1/gammadot0|\beps_well\b|\btau\b|dimensionless"
    r"|\bunits?\b(?!-)"
)
#: a file's contract, which lists its variables with their dimensions and units
CONTRACT = re.compile(r'docs/contracts\.md\s+"[\w.-]+"')
#: argparse builders: they take a parser, hold no array, and their options' help gives the units
ARGPARSE = re.compile(r"^add_\w*arguments$")


def gives_shapes_and_units(doc: str | None) -> bool:
    doc = doc or ""
    return bool(CONTRACT.search(doc) or (SHAPE.search(doc) and UNIT.search(doc)))


def documented(name: str, doc: str | None) -> bool:
    """The rule for the public function `name`: shapes and units, or for one of NO_ARRAYS a docstring
    that gives the unit of the quantity it carries (QUANTITIES) or, carrying none, any docstring."""
    if name not in NO_ARRAYS:
        return gives_shapes_and_units(doc)
    doc = doc or ""
    return bool(doc) and (name not in QUANTITIES or bool(CONTRACT.search(doc) or UNIT.search(doc)))


def module_names(package: str) -> list[str]:
    """The modules of a stage package, or for TOP_LEVEL the top-level modules (not __main__, which
    runs the command line when imported)."""
    root = importlib.import_module(package)
    if package == TOP_LEVEL:
        return [
            f"{package}.{m.name}"
            for m in pkgutil.iter_modules(root.__path__)
            if not m.ispkg and m.name != "__main__"
        ]
    return [package, *(m.name for m in pkgutil.walk_packages(root.__path__, f"{package}."))]


def public_functions(package: str):
    """(qualified name, function) of every public function defined in `package`'s modules."""
    for name in module_names(package):
        module = importlib.import_module(name)
        for attr, obj in vars(module).items():
            if inspect.isfunction(obj) and obj.__module__ == name and not attr.startswith("_"):
                if not ARGPARSE.match(attr):
                    yield f"{name}.{attr}", obj


def lacking(package: str) -> list[str]:
    """Public functions of `package` whose docstring fails the rule."""
    return [name for name, fn in public_functions(package) if not documented(name, inspect.getdoc(fn))]


@pytest.mark.parametrize(
    "doc, passes",
    [
        (None, False),
        ("Sum of the pair forces on each particle.", False),
        ("Sum of the pair forces (M, 2) on each particle.", False),  # a shape, no unit
        ("Forces in F0 on each particle.", False),  # a unit, no shape
        ("Sum of the pair forces (M, 2), F0, on each particle: (N, 2).", True),
        ("Radii (N,) in a.", True),
        ('Open and validate a tiles.nc (docs/contracts.md "tiles.nc").', True),
        ("Temperatures (k,) of the ladder in eps_well.", True),  # the MD's units
        ("Frame times (frame,) in tau.", True),
        ("Blocks (n,) of ceil(5 tau_int) samples.", False),  # tau_int is a count of samples, not tau
        ("The run in tau_n steps (frame,).", False),
    ],
)
def test_the_rule_tells_a_documented_array_from_an_undocumented_one(doc, passes):
    assert gives_shapes_and_units(doc) is passes


@pytest.mark.parametrize("package", DOCUMENTED)
def test_every_public_function_gives_shapes_and_units(package):
    assert len(list(public_functions(package))) >= 5
    assert lacking(package) == [], "docstrings without shapes and units (or a contract):\n" + "\n".join(
        lacking(package)
    )


def test_no_arrays_lists_only_public_functions_that_exist():
    everyone = {name for package in (TOP_LEVEL, *STAGE_PACKAGES) for name, _ in public_functions(package)}
    assert sorted(NO_ARRAYS - everyone) == [], "NO_ARRAYS names no (longer a) public function"
    assert not QUANTITIES & NO_QUANTITY, "a function carries a quantity or none, not both"


@pytest.mark.parametrize(
    "name, doc, passes",
    [
        ("forcespace.md.runner.find_lmp", "Path of the LAMMPS executable.", True),  # carries no quantity
        ("forcespace.md.runner.find_lmp", None, False),  # still a docstring
        ("forcespace.simulate.params.kn_of", "Normal spring constant kn at imposed stress sigma.", False),
        (
            "forcespace.simulate.params.kn_of",
            "Normal spring constant kn (F0/a) at stress sigma (sigma0).",
            True,
        ),
        ("forcespace.io.open_dataset", "Open a netCDF file.", False),  # it returns an array: not of NO_ARRAYS
    ],
)
def test_the_rule_asks_a_function_without_arrays_only_for_its_unit(name, doc, passes):
    assert documented(name, doc) is passes


def test_every_package_is_documented():
    assert sorted(DOCUMENTED) == sorted((TOP_LEVEL, *STAGE_PACKAGES))
