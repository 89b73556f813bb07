"""Imported last by the agent fork server: move every preloaded object out of the GC's reach.

``gc.freeze()`` keeps the collector from touching (and so copying) the pages of objects
that the fork server imported, which lowers each forked agent's proportional set size.
"""

import gc

gc.collect()
gc.freeze()
