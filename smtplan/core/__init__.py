"""The shared vocabulary below every stage of the pipeline.

Positions and errors (:mod:`~smtplan.core.errors`), activity names, roles and readings
(:mod:`~smtplan.core.refs`), tracking labels (:mod:`~smtplan.core.why`), the Allen relation
table (:mod:`~smtplan.core.relations`), the norm switch and schedule
(:mod:`~smtplan.core.norms`), planner settings (:mod:`~smtplan.core.settings`), the words of
messages (did-you-mean, the echo of a value: :mod:`~smtplan.core.words`) and the one positioned
TOML reader (:mod:`~smtplan.core.toml`).  Nothing here imports another part of
smtplan.
"""
