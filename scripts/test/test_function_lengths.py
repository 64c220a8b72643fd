"""scripts/function_lengths.py on a small git tree with known function lengths: a long C++ and a
long Python function are reported (exit 1), one with a `one piece:` reason is not, tests are not
production code, and a tree without long functions passes (exit 0)."""
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "function_lengths.py"


def _cxx(name, n):
    body = "".join("  x += %d;\n" % i for i in range(n - 4))  # n lines with the braces
    return "int %s() {\n  int x = 0;\n%s  return x;\n}\n" % (name, body)


def _py(name, n):
    return "def %s():\n    x = 0\n%s    return x\n" % (
        name, "".join("    x += %d\n" % i for i in range(n - 3)))


def _tree(tmp_path, files):
    for rel, text in files.items():
        p = tmp_path / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)
    subprocess.run(["git", "init", "-q"], cwd=tmp_path, check=True)
    subprocess.run(["git", "add", "."], cwd=tmp_path, check=True)
    return tmp_path


def _run(root):
    return subprocess.run([sys.executable, str(SCRIPT), "--root", str(root)], capture_output=True,
                          text=True)


def test_long_functions_reported_explained_and_tests_not(tmp_path):
    root = _tree(tmp_path, {
        "pkg/src/a.cpp": _cxx("shortOne", 20) + _cxx("longOne", 130),
        "pkg/src/b.cpp": "// one piece: the hot loop stays inline\n" + _cxx("hotLoop", 150),
        "pkg/src/m.py": _py("short_one", 30) + "\n\n" + _py("long_one", 120),
        "pkg/nodes/node": "#!/usr/bin/env python3\n" + _py("long_node", 105),
        "pkg/test/test_x.py": _py("long_test", 300),
        "pkg/test/t.cpp": _cxx("longTest", 300),
    })
    r = _run(root)
    assert r.returncode == 1, r.stdout + r.stderr
    out = r.stdout
    assert "  130 pkg/src/a.cpp:21 longOne" in out, out
    assert "  120 pkg/src/m.py:" in out and "long_one" in out, out
    assert "  105 pkg/nodes/node:2 long_node" in out, out
    for absent in ("shortOne", "short_one", "hotLoop", "long_test", "longTest"):
        assert absent not in out, (absent, out)
    assert "3 production function(s) over 100 lines without a `one piece:` reason (1 explained)" \
        in out, out


def test_tree_without_long_functions_passes(tmp_path):
    root = _tree(tmp_path, {"pkg/src/a.cpp": _cxx("fine", 100), "pkg/src/m.py": _py("fine", 100)})
    r = _run(root)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "0 production function(s) over 100 lines" in r.stdout, r.stdout
