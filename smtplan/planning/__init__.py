"""Causal planning and scheduling: the activity network, its Z3 encoding, plans."""
