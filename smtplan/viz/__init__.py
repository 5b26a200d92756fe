"""Figures: timelines, networks, the world map, each saved as PNG, PDF and SVG with its caption
beside it (:mod:`~smtplan.viz.save`); plotting never solves."""
