"""The temporal core: Allen relations as difference constraints, STNs, their Z3 encoding."""
