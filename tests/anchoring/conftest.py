"""Fixtures of the anchoring tests (the drawings are in ``anchoring_synthetic``)."""

from __future__ import annotations

import pytest
from anchoring_synthetic import Office, draw_office


@pytest.fixture(scope="session")
def office() -> Office:
    return draw_office()
