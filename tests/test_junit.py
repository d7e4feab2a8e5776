"""`fxsmc validate --junit FILE`: the verdicts as a JUnit XML report, checked as CI systems
read it: read back by junitparser (the parser many CI report tools use) and valid against
tests/junit/junit.xsd (our schema of the structure those readers take; with xmlschema). One test
case per signal; a failing signal is a <failure> whose message gives the worst excursion and
its time. Negative control: a malformed report fails the schema check."""
from pathlib import Path

import junitparser          # the test extra (pyproject.toml)
import numpy as np
import pytest
import xmlschema

from fxsmc.cli import main
from fxsmc.results import traces

SCHEMA = xmlschema.XMLSchema(str(Path(__file__).parent / "junit" / "junit.xsd"))


def write(path, t, **cols):
    traces.write_csv(path, dict(time=t, **cols), ["time", *cols])
    return path


def report(tmp_path, shift_b):
    """validate's exit code and JUnit report of a result whose b is off by shift_b from
    t = 0.5 s, against tolerances abs 1e-3 for a and b."""
    t = np.linspace(0, 1, 101)
    ref = write(tmp_path / "ref.csv", t, a=np.cos(t), b=np.sin(t))
    res = write(tmp_path / "res.csv", t, a=np.cos(t) + 1e-4,
                b=np.sin(t) + np.where(t >= 0.5, shift_b, 0.0))
    tol = tmp_path / "tol.json"
    tol.write_text('{"signals": {"a": {"abs": 1e-3}, "b": {"abs": 1e-3}}}')
    xml = tmp_path / "report.xml"
    code = main(["validate", str(res), "--reference", str(ref), "--tolerances", str(tol),
                 "--junit", str(xml), "--plots", str(tmp_path / "plots")])
    return code, xml


def test_a_passing_validation_is_a_valid_report_of_passed_cases(tmp_path):
    code, xml = report(tmp_path, 0.0)
    assert code == 0
    SCHEMA.validate(str(xml))
    [suite] = list(junitparser.JUnitXml.fromfile(str(xml)))
    assert (suite.tests, suite.failures, suite.errors) == (2, 0, 0)
    cases = {c.name: c for c in suite}
    assert sorted(cases) == ["a", "b"] and all(c.is_passed for c in cases.values())
    assert "max |result - reference| 0.0001 at t = 0 s" in cases["a"].system_out


def test_a_failing_signal_is_a_failure_with_its_worst_deviation_and_time(tmp_path):
    code, xml = report(tmp_path, 0.05)
    assert code == 1
    SCHEMA.validate(str(xml))
    [suite] = list(junitparser.JUnitXml.fromfile(str(xml)))
    assert (suite.tests, suite.failures) == (2, 1)
    cases = {c.name: c for c in suite}
    assert cases["a"].is_passed
    [failure] = cases["b"].result
    assert isinstance(failure, junitparser.Failure)
    assert failure.message == ("b: 0.049 outside the tube at t = 0.5 s; max |result - "
                               "reference| 0.05 at t = 0.5 s (abs 0.001, rel 0, time 0 s)")


@pytest.mark.parametrize("edit", [
    lambda x: x.replace(' name="b"', "", 1),                # a test case without its name
    lambda x: x.replace("<failure ", "<fail ", 1).replace("</failure>", "</fail>", 1),
    lambda x: x.replace(' tests="2" failures="1" errors="0" skipped', ' skipped', 1),
])
def test_a_malformed_report_fails_the_schema(tmp_path, edit):
    _, xml = report(tmp_path, 0.05)
    text = xml.read_text()
    bad = tmp_path / "bad.xml"
    bad.write_text(edit(text))
    assert bad.read_text() != text
    with pytest.raises(xmlschema.XMLSchemaValidationError):
        SCHEMA.validate(str(bad))
