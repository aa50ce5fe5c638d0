#!/usr/bin/env python3
from fsa_evolve.ros.jasmine import main
raise SystemExit(main())
