"""``python -m swarm_maps`` runs ``swarm maps`` (see :mod:`swarm_maps.cli`)."""

from swarm_maps.cli import main

raise SystemExit(main())
