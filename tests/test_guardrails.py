"""Guardrails of the code base that a linter does not check.

* No function of the core (src/faultmanager) is longer than 60 lines, except a
  written-out hot path that says so in its text and names the test that pins it.
* The seven-sensor tuple is written once (faultmanager.classes.SENSORS).
"""

import ast
import re

import pytest

from servoaxis import paths

CORE = paths.ROOT / "src" / "faultmanager"
MAX_LINES = 60
HOT = re.compile(r"written-out\s+hot\s+path", re.I)
PINNED = re.compile(r"(tests/test_\w+\.py)(?:::(\w+))?")


def _functions(root):
    for f in sorted(root.rglob("*.py")):
        tree = ast.parse(f.read_text())
        for node in ast.walk(tree):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                yield f, node


def test_core_functions_are_short_or_named_hot_paths():
    long = []
    for f, node in _functions(CORE):
        n = node.end_lineno - node.lineno + 1
        if n <= MAX_LINES:
            continue
        text = "\n".join(f.read_text().splitlines()[node.lineno - 1 : node.end_lineno])
        pins = PINNED.findall(text)
        if not (HOT.search(text) and pins):
            long.append(f"{f.relative_to(paths.ROOT)}:{node.lineno} {node.name} ({n} lines)")
            continue
        for test_file, test_name in pins:  # the named test must exist
            src = (paths.ROOT / test_file).read_text()
            assert not test_name or f"def {test_name}(" in src, f"{node.name}: {test_file}::{test_name} missing"
    assert not long, "functions over 60 lines that are not named hot paths: " + "; ".join(long)


@pytest.mark.parametrize("where", ["src", "tests"])
def test_the_sensor_tuple_is_written_once(where):
    pattern = re.compile(
        r"""["']p_S["'],\s*["']p_P["'],\s*["']p_A["'],\s*["']p_B["'],\s*["']T_P["'],\s*["']y_V["'],\s*["']y["']\s*[)\]]"""
    )
    found = [
        f"{f.relative_to(paths.ROOT)}"
        for f in sorted((paths.ROOT / where).rglob("*.py"))
        if pattern.search(f.read_text()) and f.name != "classes.py" and f.name != "test_guardrails.py"
    ]
    assert not found, f"the seven sensors typed out again (use faultmanager.classes.SENSORS): {found}"


def test_the_core_needs_no_numpy_or_scipy_at_run_time():
    """FaultManager.fmu carries only the standard library: a Manager runs without numpy and scipy."""
    import subprocess
    import sys

    code = (
        "import sys, math\nfrom faultmanager import Manager, Params\n"
        "m = Manager(Params(u_available=True))\n"
        "for k in range(300): m.step(80e5, 79.5e5, 40e5, 30e5, 313.15, 1e-4 * math.sin(k / 50), 0.15, 0.1)\n"
        "print(sorted(n for n in sys.modules if n.split('.')[0] in ('numpy', 'scipy')))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout
