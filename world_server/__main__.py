"""`python -m world_server`."""

from world_server.node import main

raise SystemExit(main())
