"""Strict YAML loading and the frozen run configs (curricula, worlds, generator, stages)."""
