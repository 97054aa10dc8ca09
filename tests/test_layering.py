"""The layers (estimator/ imports neither odobench.sim nor odobench.optimize) and the facts all
layers share, each with one home (odobench.conventions, odobench.versions, …)."""

import ast
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

import odobench.estimator
from odobench import conventions, versions
from odobench.estimator import model
from odobench.optimize.realdrive import reallog
from odobench.optimize.report import recording
from odobench.sim import datasets as sim_datasets
from odobench.sim import drive, record, vehicle
from odobench.sim.sensors import corrupt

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


def test_one_measurement_order_for_sensors_filter_and_logs():
    w = conventions.WHEELS
    assert w == ("fl", "fr", "rl", "rr")
    expected = (*(f"wheel_speed_{x}" for x in w), "yaw_rate", *(f"steer_{x}" for x in w))
    assert corrupt.CHANNELS == model.MEAS_NAMES == reallog.SIGNALS == expected
    assert model.N_MEAS == len(expected) and model.STATE_NAMES[model.EPS] == tuple(
        f"eps_{x}" for x in w
    )


def test_one_wheel_order_and_sample_time():
    for module in (record, vehicle, recording, reallog):
        assert module.WHEELS is conventions.WHEELS, module.__name__
    assert list(reallog.QUADRANTS) == list(conventions.WHEELS)
    assert drive.SAMPLE_TIME is reallog.SAMPLE_TIME is conventions.SAMPLE_TIME == 0.01


def test_one_orientation_error_wrapped_into_180_degrees():
    from odobench.optimize.tuning import evaluation, metrics

    yaw = np.array([0.1, 2 * np.pi + 0.1, -0.1 - 4 * np.pi, np.pi - 0.01, -np.pi + 0.01])
    err = metrics.orientation_error_deg(yaw, np.zeros(5))
    np.testing.assert_allclose(err, np.degrees([0.1, 0.1, 0.1, np.pi - 0.01, np.pi - 0.01]))
    assert err.max() <= 180.0
    poses = np.c_[np.zeros((5, 2)), yaw]
    np.testing.assert_array_equal(evaluation.pose_errors(poses, np.zeros((5, 3)))[1], err)
    assert recording.orientation_error_deg is metrics.orientation_error_deg


def test_vehicle_shape_is_read_from_the_mjcf(vehicle):
    root = ET.parse(vehicle.scene.parent / "vehicle.xml").getroot()
    body = root.find(".//geom[@name='body']")
    shape = vehicle.shape
    assert shape.body_half == tuple(float(v) for v in body.get("size").split())
    assert shape.tyre_radius == vehicle.geometry.tyre_radius
    assert shape.chassis_height == float(
        root.find(".//body[@name='chassis']").get("pos").split()[2]
    )
    assert 0 < shape.tyre_half_width < shape.tyre_radius


def test_one_versions_function():
    from odobench.optimize.tuning import tune

    assert tune.versions is versions.versions
    v = versions.versions()
    assert list(v) == list(versions.PACKAGES) and v is not versions.versions()
    assert versions.versions(("no-such-package-odobench",)) == {
        "no-such-package-odobench": "unknown"
    }


def test_one_table5():
    from odobench.commands import datasets as datasets_command
    from odobench.optimize.report import markdown

    assert markdown.PAPER_TABLE5 is datasets_command.PAPER_TABLE5 is sim_datasets.PAPER_TABLE5
    assert sim_datasets.PAPER_TABLE5["DSA"] == (515.0, 603.0)
    assert sim_datasets.PAPER_TABLE5["DSE"].distance_m == 219.0


# --- the import graph over every odobench module: layers, no circles, imports at the top ---

ROOTS = {  # package -> its folder (pyproject's package-dir)
    "odobench": Path(odobench.__file__).parent,
    "odobench.sim": ESTIMATOR.parent / "sim",
    "odobench.estimator": ESTIMATOR,
    "odobench.optimize": ESTIMATOR.parent / "optimize",
    "odobench.models": ESTIMATOR.parent / "models",
}
# optional or heavy dependencies a function may import where it needs them
LAZY = ("matplotlib", "rerun", "distributed", "dask", "pyswarms", "cmaes", "rosbags", "filterpy")
LAZY += ("llvmlite",)  # the kernel's compile settings ask the host's CPU features
LAZY += ("scipy",)  # scipy.stats takes most of a second to import: only where a bootstrap runs


def _modules() -> dict[str, Path]:
    found = {}
    for package, folder in ROOTS.items():
        for path in folder.rglob("*.py"):
            rel = path.relative_to(folder).with_suffix("")
            parts = [p for p in rel.parts if p != "__init__"]
            if any(p.startswith(".") or p == "__pycache__" for p in rel.parts):
                continue
            name = ".".join([package, *parts])
            if package == "odobench" and parts[:1] in (["sim"], ["estimator"], ["optimize"]):
                continue
            found[name] = path
    return found


MODULES = _modules()


def _package_of(name: str, path: Path) -> str:
    return name if path.name == "__init__.py" else name.rpartition(".")[0]


def _top_level_imports(name: str, path: Path) -> set[str]:
    """The odobench modules ``name`` imports when it is imported (not inside functions, not
    under ``if TYPE_CHECKING``)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    found: set[str] = set()

    def visit(nodes):
        for node in nodes:
            if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.dump(node.test):
                continue
            if isinstance(node, ast.Import):
                found.update(a.name for a in node.names)
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    pkg = _package_of(name, path).split(".")
                    base = ".".join(pkg[: len(pkg) - node.level + 1] + ([base] if base else []))
                found.add(base)
                found.update(f"{base}.{a.name}" for a in node.names)
            elif isinstance(node, (ast.If, ast.Try, ast.With)):
                visit(ast.iter_child_nodes(node))

    visit(tree.body)
    return {m for m in found if m in MODULES and m != name}


GRAPH = {name: _top_level_imports(name, path) for name, path in MODULES.items()}


def _reach(start: str) -> set[str]:
    seen, todo = set(), [start]
    while todo:
        for m in GRAPH[todo.pop()]:
            if m not in seen:
                seen.add(m)
                todo.append(m)
    return seen


def test_the_graph_covers_the_package():
    assert len(MODULES) > 90
    assert "odobench.optimize.studies.demo" in MODULES
    assert "odobench.estimator.ukf" in GRAPH["odobench.optimize.tuning.evaluation"]


def test_no_import_circles():
    circles = sorted(m for m in GRAPH if m in _reach(m))
    assert not circles, f"modules that import themselves through others: {circles}"


def test_sim_and_estimator_import_neither_each_other_nor_optimize():
    for name, imported in GRAPH.items():
        for layer, forbidden in (
            ("odobench.sim", ("odobench.estimator", "odobench.optimize")),
            ("odobench.estimator", ("odobench.sim", "odobench.optimize")),
        ):
            if name.startswith(layer):
                bad = [m for m in imported if m.startswith(forbidden)]
                assert not bad, f"{name} imports {bad}"


COMPUTING = (
    "odobench.optimize.tuning.evaluation",
    "odobench.sim.sensors.corrupt",
    "odobench.estimator.ukf",
)


def test_the_report_runs_no_filter_and_corrupts_no_signal():
    reports = [m for m in MODULES if m.startswith("odobench.optimize.report")]
    assert len(reports) >= 8
    for name in reports:
        bad = sorted(_reach(name) & set(COMPUTING))
        assert not bad, f"{name} reaches {bad}"
    code = (
        "import sys\n"
        + "".join(f"import {m}\n" for m in reports)
        + f"print(*sorted(m for m in sys.modules if m in {COMPUTING!r}))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


def test_imports_inside_functions_are_optional_heavy_dependencies_only():
    bad = []
    for name, path in MODULES.items():
        for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
            if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            for inner in ast.walk(node):
                if isinstance(inner, ast.Import):
                    names = [a.name for a in inner.names]
                elif isinstance(inner, ast.ImportFrom):
                    names = [inner.module or ""]
                else:
                    continue
                bad += [f"{name}: {n}" for n in names if n.split(".")[0] not in LAZY]
    assert not bad, bad
