"""Figures: timelines, networks, the world map; plotting never solves."""
