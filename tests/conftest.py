import pytest


def fmu_key(model, kind):
    """The key of a model's FMU of one kind in what fxsmc.fmi.build returns (its file's
    stem), so that no test spells an FMU file name (fxsmc.models.Model.fmu_file does)."""
    return model.fmu_file(kind)[:-len(".fmu")]


@pytest.fixture(scope="session")
def fmus(tmp_path_factory):
    """The pythonfmu FMUs and ClosedLoop.ssp, built once per test session into a temporary
    folder: {"FixedTimeSMC": path, ..., "ClosedLoop": path to the .ssp}."""
    from fxsmc.fmi import build as fmubuild
    out = tmp_path_factory.mktemp("fmus")
    return fmubuild.build(out, log=lambda s: None)


def require_tool(name, path=None, find=None):
    """The path of an external tool: `path` if the caller resolved it, else what `find()`
    returns (its exception says what is missing), else found on PATH. Missing: the test is
    skipped with the reason, except under CI=true, where it fails, so that tests needing a
    tool cannot silently stop running in CI (.ci/run installs them)."""
    import os
    import shutil
    reason = f"{name} not found"
    found = path
    if found is None and find is not None:
        try:
            found = find()
        except Exception as exc:        # the tool's own "not found" error
            reason = f"{name}: {exc}"
    elif found is None:
        found = shutil.which(name)
    if found is None:
        if os.environ.get("CI") == "true":
            pytest.fail(f"{reason} (CI=true: every tool the tests need must be installed)")
        pytest.skip(reason)
    return found
