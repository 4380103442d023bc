"""The campaign: pydantic models of the YAML, the loader with file:line errors, checks,
content keys and expansion (pure, deterministic, streaming, no Ray).
"""
