#!/usr/bin/env python3
from fsa_evolve.ros.run_fsa import main
raise SystemExit(main())
