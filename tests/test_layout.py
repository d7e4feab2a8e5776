"""The package's floors (README, layout): __main__ (python -m fxsmc) over cli and fmus over app over campaigns over results over
engines over fmi over models over arm over paper, all over the base modules (parameters, scenarios,
resources, extras, and the package's __version__). Nothing lower imports anything higher, not even lazily inside a
function, so each floor can be read, tested and changed without the ones above it."""
import re
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "fmu_src" / "fxsmc"
FLOORS = ("paper", "arm", "models", "fmi", "engines", "results", "campaigns", "app", "cli",
          "fmus", "__main__")
BASE = ("__init__", "parameters", "scenarios", "resources", "extras")
# "from fxsmc.results.metrics import X" is an import from floor results too
IMPORT = re.compile(r"^\s*from fxsmc(?:\.(\w+))?(?:\.\w+)* import (\w+)", re.M)


def floor(name):
    return -1 if name in BASE else FLOORS.index(name)


def imports_above(path):
    """The fxsmc modules a file imports from a floor above its own. The package's own
    __init__ is both: the version below everything, and fxsmc.fmu_path() on top of it."""
    own = (len(FLOORS) if path == PACKAGE / "__init__.py"
           else floor(path.relative_to(PACKAGE).parts[0].removesuffix(".py")))
    found = []
    for m in IMPORT.finditer(path.read_text()):
        target = m.group(1) or (m.group(2) if m.group(2) in FLOORS else "__init__")
        if floor(target) > own:
            found.append(target)
    return found


@pytest.mark.parametrize("path", sorted(PACKAGE.rglob("*.py")), ids=lambda p: str(
    p.relative_to(PACKAGE)))
def test_nothing_lower_imports_anything_higher(path):
    assert imports_above(path) == []


def test_the_check_sees_a_wrong_import(tmp_path, monkeypatch):
    """Negative control: a paper module importing an engine, or a module of results, is
    caught."""
    fake = PACKAGE / "paper" / "controllers.py"
    text = fake.read_text() + ("\n\ndef f():\n    from fxsmc.engines import trace\n"
                               "    from fxsmc.results.metrics import BANDS\n")
    monkeypatch.setattr(Path, "read_text", lambda self: text if self == fake else
                        Path.read_bytes(self).decode())
    assert imports_above(fake) == ["engines", "results"]
