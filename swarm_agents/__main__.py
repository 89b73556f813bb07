"""`python -m swarm_agents`."""

from swarm_agents.node import main

raise SystemExit(main())
