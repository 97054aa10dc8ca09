"""The benchmark harness of odobench: a developer tool, not part of the installed package.

Run it from the repository root as ``python scripts/bench PART [--json] [--repeat N]``
(``python scripts/bench --help`` lists the parts). It measures the installed ``odobench``
through its public functions only; each part is a module below (``PARTS`` in ``__main__``).
"""
