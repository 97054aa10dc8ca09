"""Imports ``odobench`` from the checkout named by ``$ODOBENCH_CHECKOUT`` instead of the
installed one: put this folder on ``$PYTHONPATH`` and every Python process started with that
environment (a benchmark's runner and its Dask workers alike) runs that checkout's code.

The package's top-level folders map as in its pyproject (``odobench.sim`` is ``sim/``, …);
its subpackages are found below them as usual."""

import importlib.abc
import importlib.util
import os
import sys
from pathlib import Path

ROOTS = {
    "odobench": "odobench",
    "odobench.sim": "sim",
    "odobench.estimator": "estimator",
    "odobench.optimize": "optimize",
    "odobench.models": "models",
}


class CheckoutFinder(importlib.abc.MetaPathFinder):
    """The specs of ``ROOTS`` from the checkout's folders."""

    def __init__(self, checkout: Path):
        self.checkout = checkout

    def find_spec(self, name, path=None, target=None):
        folder = ROOTS.get(name)
        if folder is None:
            return None
        init = self.checkout / folder / "__init__.py"
        return importlib.util.spec_from_file_location(
            name, init, submodule_search_locations=[str(init.parent)]
        )


_checkout = os.environ.get("ODOBENCH_CHECKOUT")
if _checkout:
    sys.meta_path.insert(0, CheckoutFinder(Path(_checkout).resolve()))
