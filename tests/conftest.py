"""Shared test settings: hypothesis runs derandomised (the same examples on every run and
machine, as CI needs), with no example database and no per-example deadline (property tests
bound their own time where a hang is the failure they look for)."""

from hypothesis import settings

settings.register_profile("violinhand", derandomize=True, database=None, deadline=None)
settings.load_profile("violinhand")
