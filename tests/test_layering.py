"""The layers: estimator/ imports neither odobench.sim nor odobench.optimize."""

import ast
import subprocess
import sys
from pathlib import Path

import odobench.estimator

ESTIMATOR = Path(odobench.estimator.__file__).parent
FORBIDDEN = ("odobench.sim", "odobench.optimize")


def _imported_names(path: Path) -> list[str]:
    names = []
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            names += [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:  # relative: resolve against odobench.estimator
                base = "odobench.estimator" if node.level == 1 else "odobench"
                names.append(f"{base}.{node.module}" if node.module else base)
            else:
                names.append(node.module)
    return names


def _forbidden(name: str) -> bool:
    return any(name == f or name.startswith(f + ".") for f in FORBIDDEN)


def test_estimator_sources_import_neither_sim_nor_optimize():
    files = sorted(ESTIMATOR.glob("*.py"))
    assert len(files) >= 6
    bad = {f.name: n for f in files for n in _imported_names(f) if _forbidden(n)}
    assert not bad, f"estimator/ imports the layers above it: {bad}"


def test_importing_the_estimator_loads_neither_sim_nor_optimize():
    modules = ", ".join(
        f"odobench.estimator.{f.stem}"
        for f in sorted(ESTIMATOR.glob("*.py"))
        if f.stem not in ("__init__", "oracle")
    )
    code = f"import sys, {modules}\nprint(*(m for m in sys.modules if m.startswith({FORBIDDEN})))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
