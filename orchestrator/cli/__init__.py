"""The typer app ``graspcamp`` (``orchestrator.cli.main:main``), its command modules, live views
and exports. ``python -m orchestrator.cli`` runs it.
"""
