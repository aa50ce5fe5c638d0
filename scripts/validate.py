#!/usr/bin/env python3
from fsa_evolve.cli import validate_main
if __name__ == "__main__":
    raise SystemExit(validate_main())
