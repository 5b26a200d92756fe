"""Scenarios: the TOML files that name a domain, readings, goals and settings."""
