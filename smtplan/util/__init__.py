"""Small helpers shared by several stages (no solver, no plotting)."""
