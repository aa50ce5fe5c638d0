"""The Jasmine swarm of "Stability of On-Line and On-Board Evolving of Adaptive Collective Behavior":
Moore automata, their phenome strings, on-board evolution and a Jasmine arena."""
