#!/usr/bin/env python3
from fsa_evolve.ros.description import main
raise SystemExit(main())
