"""Fuzzing the readers, the planner and the command line (see :mod:`tests.fuzz.harness`)."""
