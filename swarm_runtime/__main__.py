"""`python -m swarm_runtime` = the `swarm` command."""

from swarm_runtime.cli import main

raise SystemExit(main())
