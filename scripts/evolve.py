#!/usr/bin/env python3
from fsa_evolve.cli import evolve_main
raise SystemExit(evolve_main())
