import pytest


@pytest.fixture(scope="session")
def fmus(tmp_path_factory):
    """The pythonfmu FMUs and ClosedLoop.ssp, built once per test session into a temporary
    folder: {"FixedTimeSMC": path, ..., "ClosedLoop": path to the .ssp}."""
    from fxsmc import fmubuild
    out = tmp_path_factory.mktemp("fmus")
    return fmubuild.build(out, log=lambda s: None)


def require_tool(name, path=None):
    """The path of an external tool (`path` if the caller resolved it, else found on PATH).
    Missing: the test is skipped with the reason, except under CI=true, where it fails, so
    that tests needing a tool cannot silently stop running in CI (.ci/run installs them)."""
    import os
    import shutil
    found = path or shutil.which(name)
    if found is None:
        reason = f"{name} not found"
        if os.environ.get("CI") == "true":
            pytest.fail(f"{reason} (CI=true: every tool the tests need must be installed)")
        pytest.skip(reason)
    return found
