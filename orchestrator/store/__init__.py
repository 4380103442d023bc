"""Durable state: the SQLite store (WAL, versioned migrations), the artifact store and the
``Layout`` of every path of a state directory (``$GRASPCAMP_HOME``, or where a store was opened).
"""
