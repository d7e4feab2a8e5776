"""The optional parts of fxsmc and the extra that installs each (pyproject.toml): a user of
the FMUs, of `simulate` or of `validate` needs none of them; a command that needs one says
which in one line (MissingExtra), instead of failing on an import."""
import importlib

# module -> the extra of pyproject.toml that installs it
EXTRA = {"matplotlib": "plots", "libcosimpy": "libcosim", "dask": "campaigns",
         "distributed": "campaigns", "cma": "campaigns"}


class MissingExtra(ImportError):
    """A command needs an optional package that is not installed."""


def require(module, what):
    """Import `module` (a key of EXTRA) for `what` (e.g. "fxsmc sweep"), or raise MissingExtra
    naming the extra that installs it."""
    try:
        return importlib.import_module(module)
    except ImportError:
        extra = EXTRA[module.split(".")[0]]
        raise MissingExtra(f"{what} needs {module.split('.')[0]}: pip install "
                           f"'fxsmc[{extra}]'") from None
