"""The README's Python example, executed verbatim (with runs/demo a trained run)."""

import os
import pathlib
import re
import subprocess
import sys

README = pathlib.Path(__file__).resolve().parents[2] / "README.md"


def readme_example():
    text = README.read_text()
    match = re.search(r"<!-- python-example[^>]*-->\s*```python\n(.*?)```", text, re.S)
    assert match, "README.md has no python-example block"
    return match.group(1)


def test_readme_example_runs_verbatim(tmp_path, trained_run):
    code = readme_example()
    assert len(code.strip().splitlines()) <= 6
    (tmp_path / "runs").mkdir()
    os.symlink(trained_run, tmp_path / "runs" / "demo")
    proc = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True,
                          env=dict(os.environ))
    assert proc.returncode == 0, proc.stderr
    outcome, success = proc.stdout.split()
    assert outcome in {"success", "collision", "crossing", "timeout"}
    assert 0.0 <= float(success) <= 1.0
