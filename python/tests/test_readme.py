"""The README's OpenMDAO example runs and prints what the README says."""

import contextlib
import io
import re

from conftest import ROOT


def test_readme_openmdao_example(maewing2):
    readme = (ROOT / "README.md").read_text()
    block = readme.split("<!-- readme-openmdao-example -->", 1)[1]
    code = block.split("```python\n", 1)[1].split("```", 1)[0]
    shown = block.split("```text\n", 1)[1].split("```", 1)[0].splitlines()[1:]
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code.replace('"studies/maewing2.toml"', repr(maewing2)), "README", "exec"), {})
    printed = out.getvalue().splitlines()
    # the optimum lines exactly; the check_partials line up to its FD noise
    assert printed[:3] == shown[:3]
    worst = float(re.search(r"difference ([0-9.e+-]+)", printed[3]).group(1))
    assert worst < 1e-5 and printed[3].endswith("over 4 partials")
