"""Helpers every layer may use: where the shipped files are, atomic writes, the checked-YAML field reader."""
