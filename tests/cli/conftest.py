"""Fixtures of the command-line tests."""

from __future__ import annotations

import pytest

from lgts import cli as lgts_cli


@pytest.fixture
def run_lgts(capsys):
    """Run ``lgts ARGS...`` in-process: ``(status, stdout, stderr)``."""
    def run(*args):
        status = lgts_cli.main([str(a) for a in args])
        out, err = capsys.readouterr()
        return status, out, err

    return run
