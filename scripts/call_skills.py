#!/usr/bin/env python3
from fsa_evolve.ros.call_skill import main
raise SystemExit(main())
