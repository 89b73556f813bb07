"""Imported first by the agent fork server: it dies with the launcher (parent-death signal).

``multiprocessing``'s fork server does not exit while it has live children, so without
this a SIGKILLed launcher would leave the fork server and every agent behind. The agents
forked from it carry their own parent-death signal (:func:`swarm_runtime.procs._agent_entry`).
"""

from swarm_runtime.procs import set_pdeathsig

set_pdeathsig()
