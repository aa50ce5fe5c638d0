#!/usr/bin/env python3
from fsa_evolve.ros.executive import main
raise SystemExit(main())
