"""The documentation's Python examples run and print what they say: the
README's short example, and the OpenMDAO flutter-margin script of
docs/python.md."""

import contextlib
import io
import re

import numpy as np

from conftest import ROOT


def _run(code, maewing2):
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code.replace('"studies/maewing2.toml"', repr(maewing2)), "example", "exec"), {})
    return out.getvalue()


def _block(text, marker, lang):
    return text.split(marker, 1)[1].split(f"```{lang}\n", 1)[1].split("```", 1)[0]


def test_readme_python_example(maewing2):
    readme = (ROOT / "README.md").read_text()
    marker = "<!-- readme-python-example -->"
    printed = _run(_block(readme, marker, "python"), maewing2)
    number = r"-?\d+\.\d+(?:e[+-]?\d+)?"
    got = [float(x) for x in re.findall(number, printed)]
    shown = [float(x) for x in re.findall(number, _block(readme, marker, "text"))]
    # two values and a 2x2 Jacobian, as printed by numpy (8 significant digits)
    assert len(got) == len(shown) == 6
    np.testing.assert_allclose(got, shown, rtol=2e-8, atol=1e-8)


def test_docs_openmdao_example(maewing2):
    doc = (ROOT / "docs" / "python.md").read_text()
    marker = "<!-- readme-openmdao-example -->"
    code = _block(doc, marker, "python")
    shown = _block(doc, marker, "text").splitlines()[1:]
    printed = _run(code, maewing2).splitlines()
    # the optimum lines exactly; the check_partials line up to its FD noise
    assert printed[:3] == shown[:3]
    worst = float(re.search(r"difference ([0-9.e+-]+)", printed[3]).group(1))
    assert worst < 1e-5 and printed[3].endswith("over 4 partials")
