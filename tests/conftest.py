"""Hypothesis runs derandomized (the same examples on every run, so CI cannot flake) and
without the speed health check (a loaded CI machine is slow, not wrong)."""
from hypothesis import HealthCheck, settings

settings.register_profile("lts2smv", derandomize=True, suppress_health_check=[HealthCheck.too_slow], deadline=None)
settings.load_profile("lts2smv")
