#!/usr/bin/env python3
from fsa_evolve.ros.viewer import main
raise SystemExit(main())
