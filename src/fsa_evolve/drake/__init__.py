"""The Drake layer: the PR2 model, reachability and pushing physics. The only importer of pydrake."""
