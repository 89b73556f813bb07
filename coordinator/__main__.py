"""`python -m coordinator`."""

from coordinator.node import main

raise SystemExit(main())
