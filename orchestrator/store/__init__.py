"""Durable state: the SQLite store (WAL, versioned migrations), the artifact store and the
Layout of every path under ``$GRASPCAMP_HOME``.
"""
