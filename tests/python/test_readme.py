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


def test_readme_commands_make_the_run_the_example_loads(tmp_path):
    """README's own `train ... --name demo` line (verbatim but for the spa-cli path) makes the
    runs/demo that its Python example loads; the example then runs in that directory."""
    import pytest

    cli = os.environ.get("SPA_CLI")
    if not cli:
        pytest.skip("SPA_CLI is not set (a spa-cli with the learners is needed to train)")
    text = README.read_text()
    lines = [l for l in text.splitlines() if l.startswith("$cli train") and "--name demo" in l]
    assert len(lines) == 1, "README.md has no single `$cli train ... --name demo` line"
    command = lines[0].split("#")[0].replace("$cli", cli)
    proc = subprocess.run(["bash", "-c", command], cwd=tmp_path, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert (tmp_path / "runs" / "demo" / "checkpoints" / "latest.ckpt").is_file()
    proc = subprocess.run([sys.executable, "-c", readme_example()], cwd=tmp_path, capture_output=True, text=True,
                          env=dict(os.environ))
    assert proc.returncode == 0, proc.stderr
    outcome, success = proc.stdout.split()
    assert outcome in {"success", "collision", "crossing", "timeout"}
