"""The models of the method, as data: one registry entry per model (see registry.py)."""
