#!/usr/bin/env python3
from fsa_evolve.cli import validate_main
raise SystemExit(validate_main())
