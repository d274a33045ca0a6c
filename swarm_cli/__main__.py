"""``python -m swarm_cli``: the ``swarm-env`` command."""

from swarm_cli import main

raise SystemExit(main())
