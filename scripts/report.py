#!/usr/bin/env python3
from fsa_evolve.cli import report_main
if __name__ == "__main__":
    raise SystemExit(report_main())
