#!/usr/bin/env python3
from fsa_evolve.ros.drake_robot import main
raise SystemExit(main())
