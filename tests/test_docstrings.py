"""Every public function says what its arrays are: its docstring gives their shapes and units, or
names the file contract (docs/contracts.md) that gives them for a dataset. Checked for the stage
packages listed in DOCUMENTED; `lacking` lists what is left in the others."""

import importlib
import inspect
import pkgutil
import re

import pytest

#: the packages whose every public function passes (more join as their docstrings are completed)
DOCUMENTED = ("forcespace.tiling", "forcespace.clusters", "forcespace.rheology", "forcespace.potential")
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


def public_functions(package: str):
    """(qualified name, function) of every public function defined in `package`'s modules."""
    root = importlib.import_module(package)
    names = [package, *(m.name for m in pkgutil.walk_packages(root.__path__, f"{package}."))]
    for name in names:
        module = importlib.import_module(name)
        for attr, obj in vars(module).items():
            if inspect.isfunction(obj) and obj.__module__ == name and not attr.startswith("_"):
                if not ARGPARSE.match(attr):
                    yield f"{name}.{attr}", obj


def lacking(package: str) -> list[str]:
    """Public functions of `package` whose docstring fails the rule."""
    return [name for name, fn in public_functions(package) if not gives_shapes_and_units(inspect.getdoc(fn))]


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
