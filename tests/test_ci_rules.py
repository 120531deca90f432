"""The CI rules of tests/conftest.py on a small test file run by pytest itself: under CI=true a skip for missing
reference data (../shared) or a missing optional extra is a failure; any other skip stays a skip."""

from __future__ import annotations

import pytest

INNER = '''
import pytest


def test_needs_shared():
    pytest.skip("CMU clip not found at /x (../shared is absent)")


def test_needs_an_extra():
    pytest.importorskip("r1opt_no_such_module", reason="it is not installed (optional extra r1opt[cluster])")


@pytest.fixture
def data():
    pytest.skip("reference URDF not found (../shared is absent)")


def test_needs_shared_in_a_fixture(data):
    pass


def test_other_skip():
    pytest.skip("not applicable on this platform")
'''


@pytest.mark.parametrize("ci, failed, errors, skipped", [("true", 2, 1, 1), ("", 0, 0, 4), ("false", 0, 0, 4)])
def test_ci_turns_required_skips_into_failures(pytester, monkeypatch, ci, failed, errors, skipped):
    monkeypatch.setenv("CI", ci)
    pytester.makeconftest("from tests.conftest import pytest_runtest_makereport  # noqa: F401\n")
    pytester.makepyfile(test_inner=INNER)
    result = pytester.runpytest_inprocess("-p", "no:cacheprovider")
    result.assert_outcomes(failed=failed, errors=errors, skipped=skipped)
    if ci == "true":
        result.stdout.fnmatch_lines(["*CI=true: this test must run in CI*../shared is absent*"])
