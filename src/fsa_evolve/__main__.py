"""``python -m fsa_evolve`` is the ``fsa-evolve`` command."""

from fsa_evolve.cli import main

raise SystemExit(main())
