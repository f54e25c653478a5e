"""Which real model checkers a test may use: skipped only when a tool is absent and
LTS2SMV_REQUIRE_CHECKERS is unset; with it set (CI) a missing tool fails the test."""
import os

import pytest

from lts2smv.checking.checkers import find_nusmv

REQUIRE = bool(os.environ.get("LTS2SMV_REQUIRE_CHECKERS"))


def need_nusmv():
    if find_nusmv() is None:
        if REQUIRE:
            pytest.fail("LTS2SMV_REQUIRE_CHECKERS is set but NuSMV is missing: run bash scripts/install-nusmv.sh and set $NUSMV")
        pytest.skip("NuSMV not found ($NUSMV, PATH, ~/.cache/lts2smv); run bash scripts/install-nusmv.sh")


def need_storm():
    try:
        import stormpy  # noqa: F401
    except ImportError:
        if REQUIRE:
            pytest.fail("LTS2SMV_REQUIRE_CHECKERS is set but stormpy is missing: pip install -e '.[storm]'")
        pytest.skip("stormpy not installed; pip install -e '.[storm]'")
