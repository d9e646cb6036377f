"""The package's layout: layers import only downward, no cycles, no private names across modules, short functions,
library errors in the API's words, and a light ``import bnp``."""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "bnp"

#: module or package -> layer; a module may import its own layer's modules and lower layers only
LAYERS = {
    "bnp.physics": 1,
    "bnp.defaults": 2, "bnp.variables": 2, "bnp.validation": 2, "bnp.provenance": 2, "bnp.files": 2, "bnp.model": 2,
    "bnp.cube": 3, "bnp.grid": 3,
    "bnp.analysis": 4, "bnp.compare": 4,
    "bnp.plots": 5, "bnp.report": 5,
    "bnp.workflow": 6,
    "bnp.cli": 7, "bnp.__main__": 7,
}
MAX_BODY_LINES = 60


def modules():
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = list(path.relative_to(ROOT).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        yield ".".join(parts), path


def layer(name):
    best = max((k for k in LAYERS if name == k or name.startswith(k + ".")), key=len, default=None)
    return LAYERS[best] if best else None


def imports(name, path):
    """(imported bnp module, names taken) for every import in the module, at any depth (lazy imports too)."""
    pkg = name if path.name == "__init__.py" else name.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg.split(".")[: len(pkg.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.startswith("bnp"):
                yield target, [a.name for a in node.names]
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name.startswith("bnp"):
                    yield a.name, []


@pytest.mark.parametrize("name, path", list(modules()), ids=lambda x: str(x) if isinstance(x, str) else "")
def test_every_module_imports_only_its_own_layer_and_below(name, path):
    if name == "bnp":
        return                                    # the package's lazy public API re-exports from every layer
    mine = layer(name)
    assert mine is not None, f"{name} belongs to no layer of tests/test_layout.py"
    for target, names in imports(name, path):
        if target == "bnp":
            continue
        assert layer(target) <= mine, f"{name} (layer {mine}) imports {target} (layer {layer(target)})"
        private = [n for n in names if n.startswith("_") and not n.startswith("__")]
        assert not private or target == name, f"{name} imports private {private} from {target}"


def test_no_import_cycle_between_modules():
    mods = dict(modules())
    graph = {m: set() for m in mods}
    for m, p in mods.items():
        for target, names in imports(m, p):
            dests = {f"{target}.{n}" for n in names if f"{target}.{n}" in mods} or {target}
            graph[m] |= {d for d in dests if d in mods and d != m and not m.startswith(d + ".")}
    state = {}

    def visit(u, stack):
        state[u] = 1
        for v in sorted(graph[u]):
            assert state.get(v) != 1, "import cycle: " + " -> ".join(stack[stack.index(v):] + [v])
            if not state.get(v):
                visit(v, stack + [v])
        state[u] = 2

    for m in graph:
        if not state.get(m):
            visit(m, [m])


def test_no_function_body_is_longer_than_60_lines():
    long = []
    for name, path in modules():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                body = node.body
                has_doc = isinstance(body[0], ast.Expr) and isinstance(getattr(body[0], "value", None), ast.Constant)
                start = body[1].lineno if has_doc and len(body) > 1 else body[0].lineno
                if node.end_lineno - start + 1 > MAX_BODY_LINES:
                    long.append(f"{name}.{node.name}: {node.end_lineno - start + 1} lines")
    assert not long, long


def test_library_errors_name_parameters_not_command_line_flags():
    """Only bnp.cli speaks in flags; everything below raises in the API's words."""
    found = []
    for name, path in modules():
        if name in ("bnp.cli", "bnp.__main__"):
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Raise) and node.exc is not None:
                for const in ast.walk(node.exc):
                    if isinstance(const, ast.Constant) and isinstance(const.value, str) and \
                            (" --" in f" {const.value}" or const.value.startswith("-o ")):
                        found.append(f"{name}:{node.lineno}: {const.value!r}")
    assert not found, found


def test_import_bnp_loads_numpy_and_the_physics_only():
    code = ("import sys, bnp; heavy = ('xarray', 'dask', 'distributed', 'holoviews', 'bokeh', 'panel', "
            "'matplotlib', 'netCDF4', 'h5py', 'scipy'); print([m for m in heavy if m in sys.modules])")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert r.stdout.strip() == "[]"


def test_the_public_names_of_the_readme_resolve():
    import bnp

    for name in ("evaluate", "exact_thresholds", "critical_size_ratio", "thresholds", "load_spec", "run_study",
                 "open_cube", "study_dataset", "MODEL_VERSION", "__version__"):
        assert getattr(bnp, name) is not None
    assert bnp.grid.study_dataset is bnp.study_dataset and callable(bnp.compare.compare)
    code = ("import bnp.grid, bnp.compare; from bnp.grid import study_dataset; from bnp.compare import compare; "
            "import bnp.cube.grid, bnp.analysis.compare; "
            "assert bnp.grid is bnp.cube.grid and bnp.compare is bnp.analysis.compare; print('ok')")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.stdout.strip() == "ok", r.stderr


@pytest.mark.parametrize("name, path", [(n, p) for n, p in modules() if p.name != "__init__.py"],
                         ids=lambda x: str(x) if isinstance(x, str) else "")
def test_every_public_function_and_class_is_in_its_modules_all(name, path):
    """``__all__`` decides what the API reference shows: a new public function must join it."""
    tree = ast.parse(path.read_text())
    declared = next((ast.literal_eval(n.value) for n in tree.body if isinstance(n, ast.Assign)
                     and any(getattr(t, "id", None) == "__all__" for t in n.targets)), None)
    public = [n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef)) and not n.name.startswith("_")]
    if declared is None:
        assert not public, f"{name} defines {public} but has no __all__"
    else:
        assert set(public) <= set(declared), f"{name}: {sorted(set(public) - set(declared))} not in __all__"
