"""The optional parts of fxsmc and the extra that installs each (pyproject.toml): a user of
the FMUs, of `simulate` or of `validate` needs none of them; a command that needs one says
which in one line (MissingExtra), instead of failing on an import."""
import importlib
import importlib.util

# module -> the extra of pyproject.toml that installs it
EXTRA = {"matplotlib": "plots", "libcosimpy": "libcosim", "dask": "campaigns",
         "distributed": "campaigns", "cma": "campaigns", "ecospy": "ecos", "dash": "app",
         "plotly": "app", "playwright": "test"}


class MissingExtra(ImportError):
    """A command needs an optional package that is not installed."""


def _missing(what, modules):
    """The one line for `what` lacking `modules` (top-level names, keys of EXTRA)."""
    extras = ",".join(sorted({EXTRA[m] for m in modules}))
    return MissingExtra(f"{what} needs {', '.join(modules)}: pip install 'fxsmc[{extras}]'")


def require(module, what):
    """Import `module` (a key of EXTRA, or a submodule of one) for `what` (e.g. "fxsmc
    sweep"), or raise MissingExtra naming the extra that installs it."""
    try:
        return importlib.import_module(module)
    except ImportError:
        raise _missing(what, [module.split(".")[0]]) from None
    except OSError as exc:      # installed, but a library it loads is not (ecospy: libtbb12)
        raise MissingExtra(f"{what}: {module} cannot load its library: {exc}") from None


def require_all(modules, what):
    """Check that each of `modules` is installed before any work, so that a command lacking
    two extras names both in its one line rather than one per attempt. Found, not imported
    (Dask's distributed takes 0.5 s to import, which a campaign that runs in its own process
    never needs): require() imports a module where it is used, and says there if an
    installed one cannot load its library."""
    missing = []
    for module in modules:
        try:
            found = importlib.util.find_spec(module) is not None
        except (ImportError, ValueError):      # a parent package missing, a broken one
            found = False
        if not found:
            missing.append(module.split(".")[0])
    if missing:
        raise _missing(what, missing)
