"""Shared test settings: hypothesis runs derandomised (the same examples on every run and
machine, as CI needs), with no example database and no per-example deadline (property tests
bound their own time where a hang is the failure they look for). A run given pytest's
--hypothesis-seed draws that seed's examples instead, to look further or repeat a run."""

import pytest
from hypothesis import settings

settings.register_profile("violinhand", derandomize=True, database=None, deadline=None)
settings.register_profile("violinhand-seeded", database=None, deadline=None)


def pytest_configure(config: pytest.Config) -> None:
    seeded = config.getoption("hypothesis_seed", default=None) is not None
    settings.load_profile("violinhand-seeded" if seeded else "violinhand")
