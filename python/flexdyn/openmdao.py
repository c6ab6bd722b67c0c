"""OpenMDAO component over flexdyn's exact derivatives.

>>> import openmdao.api as om
>>> from flexdyn.openmdao import FlexdynComp
>>> comp = FlexdynComp(aircraft="studies/maewing2.toml",
...                    inputs={"f1": "modes[0].frequency_hz", "iyy": "mass.iyy"},
...                    outputs={"vf": "flutter.speed", "zeta_sp": "short_period.zeta"},
...                    model="elastic", range="30kt..150kt")

Inputs are registry parameters, outputs evaluation outputs, both under
their aliases as OpenMDAO variable names. A list instead of a dict uses
the names themselves with every character outside ``[A-Za-z0-9_]``
replaced by ``_`` (``modes[0].frequency_hz`` -> ``modes_0__frequency_hz``).
Values are in the aircraft file's units (declared unitless to OpenMDAO).
``compute`` evaluates values and the exact Jacobian in one call and
``compute_partials`` reuses it while the inputs are unchanged.
"""

from __future__ import annotations

import re
from typing import Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import openmdao.api as om

from . import Aircraft, FlexdynError

Spec = Union[Mapping[str, str], Sequence[str]]


def alias(name: str) -> str:
    """The OpenMDAO variable name of a flexdyn name in list form."""
    return re.sub(r"[^A-Za-z0-9_]", "_", name)


def _pairs(spec: Spec, what: str) -> List[Tuple[str, str]]:
    if isinstance(spec, Mapping):
        pairs = [(str(a), str(n)) for a, n in spec.items()]
    elif isinstance(spec, (list, tuple)):
        pairs = [(alias(n), n) for n in spec]
    else:
        raise TypeError(f"{what}: expected a dict {{alias: name}} or a list of names, found {type(spec).__name__}")
    if not pairs:
        raise ValueError(f"{what}: give at least one")
    seen: Dict[str, str] = {}
    for a, n in pairs:
        if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", a):
            raise ValueError(f"{what}: alias `{a}` (for `{n}`) is not a valid variable name")
        if a in seen:
            raise ValueError(f"{what}: `{seen[a]}` and `{n}` both map to the variable name `{a}`; give aliases")
        seen[a] = n
    return pairs


class FlexdynAnalysisError(om.AnalysisError, FlexdynError):
    """A failed evaluation inside an OpenMDAO model: an ``om.AnalysisError``
    (drivers that can back off from a failed point see one) and a
    ``FlexdynError`` with ``kind`` and ``field``."""

    def __init__(self, message: str, kind: str = "error", field: Optional[str] = None):
        super().__init__(message)
        self.message, self.kind, self.field = message, kind, field
        self.args = (message, kind, field)


class FlexdynComp(om.ExplicitComponent):
    """Registry parameters in, flexdyn outputs out, exact partials."""

    def initialize(self) -> None:
        self.options.declare("aircraft", desc="aircraft file path, or a flexdyn.Aircraft")
        self.options.declare("inputs", types=(dict, list, tuple), desc="{alias: parameter} or [parameter, ...]")
        self.options.declare("outputs", types=(dict, list, tuple), desc="{alias: output} or [output, ...]")
        self.options.declare("model", default="elastic", values=["rigid", "elastic", "sea"])
        self.options.declare("range", default=None, allow_none=True, types=str, desc="speed range, e.g. 30kt..150kt")
        self.options.declare("step", default=None, allow_none=True, types=str, desc="sweep step, e.g. 0.5kt")
        self.options.declare("set", default=None, allow_none=True, types=dict, desc="fixed parameter values")

    def setup(self) -> None:
        ac = self.options["aircraft"]
        self._aircraft = ac if isinstance(ac, Aircraft) else Aircraft.load(ac)
        self._in = _pairs(self.options["inputs"], "inputs")
        self._out = _pairs(self.options["outputs"], "outputs")
        self._params = [n for _, n in self._in]
        self._names = [n for _, n in self._out]
        initial = self._aircraft.values(self._params)
        for (a, n), x in zip(self._in, initial):
            self.add_input(a, val=float(x), desc=n)
        for a, n in self._out:
            self.add_output(a, val=0.0, desc=n)
        self._cache: Optional[Tuple[np.ndarray, np.ndarray, np.ndarray]] = None
        self.evaluations = 0

    def setup_partials(self) -> None:
        self.declare_partials(of=[a for a, _ in self._out], wrt=[a for a, _ in self._in], method="exact")

    def _evaluate(self, inputs) -> Tuple[np.ndarray, np.ndarray]:
        x = np.array([float(inputs[a][0]) for a, _ in self._in])
        if self._cache is not None and np.array_equal(self._cache[0], x):
            return self._cache[1], self._cache[2]
        values = dict(self.options["set"] or {})
        values.update(zip(self._params, x))
        try:
            v, jac = self._aircraft.evaluate(
                self._names,
                wrt=self._params,
                set=values,
                model=self.options["model"],
                range=self.options["range"],
                step=self.options["step"],
            )
        except FlexdynError as e:
            raise FlexdynAnalysisError(f"{self.pathname}: {e.message}", e.kind, e.field) from e
        self.evaluations += 1
        self._cache = (x, v, jac)
        return v, jac

    def compute(self, inputs, outputs) -> None:
        v, _ = self._evaluate(inputs)
        for (a, _), y in zip(self._out, v):
            outputs[a] = y

    def compute_partials(self, inputs, partials) -> None:
        _, jac = self._evaluate(inputs)
        for i, (oa, _) in enumerate(self._out):
            for j, (ia, _) in enumerate(self._in):
                partials[oa, ia] = jac[i, j]
