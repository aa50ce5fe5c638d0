#!/usr/bin/env python3
from fsa_evolve.ros.skills import main
raise SystemExit(main())
