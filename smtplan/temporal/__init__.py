"""The temporal core: simple temporal networks with exact bounds.

:mod:`smtplan.temporal.stn` holds an incremental simple temporal network with exact bounds and
negative-cycle explanations (:class:`~smtplan.temporal.stn.STN`), and intervals and Allen
relations (the table of :mod:`smtplan.core.relations`) placed on it.  The same networks in Z3's
difference logic are in :mod:`smtplan.encode.dl`, the one layer that knows Z3.
"""
