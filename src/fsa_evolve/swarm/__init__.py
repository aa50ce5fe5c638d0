"""The swarm of seed 001: Moore automata, their phenome strings, on-board evolution and a Jasmine arena."""
