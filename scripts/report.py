#!/usr/bin/env python3
from fsa_evolve.cli import report_main
raise SystemExit(report_main())
