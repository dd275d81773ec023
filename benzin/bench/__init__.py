"""benzin.bench: the reusable benchmark code behind ``benzin bench`` and ``benchmarks/*.py``.

``scenes`` builds the scenes, ``timing`` measures one configuration, ``runner`` runs one configuration
on a fresh device (the toolkit the suites share), ``suites`` runs them and writes the report
(``report``), ``knobs`` measures quality against time, ``peer`` runs pygfx side by side.
Method and results: docs/benchmarks.md.
"""
