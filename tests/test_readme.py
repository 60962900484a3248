"""The README's Python example runs as written, so it stays true."""

from __future__ import annotations

import pathlib
import re

import numpy as np

README = pathlib.Path(__file__).resolve().parents[1] / "README.md"


def test_readme_python_example_runs():
    code = re.search(r"## Python\n\n```python\n(.*?)```", README.read_text(), re.S).group(1)
    scope: dict = {}
    exec(compile(code, "README.md", "exec"), scope)
    m, red, plan = scope["m"], scope["red"], scope["plan"]
    assert scope["report"].is_lfs and red.model.n_modes < m.n_modes
    np.testing.assert_allclose(scope["back"].omega, m.omega, rtol=1e-8)
    assert plan.duration > 0 and scope["sim"].switch_times.size > 0
