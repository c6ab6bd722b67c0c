"""Type stubs of the native module flexdyn._flexdyn (src/python/ in the crate)."""

from os import PathLike
from typing import Mapping, Optional, Sequence, Tuple, Union, overload, Literal

import numpy as np
import numpy.typing as npt

from ._errors import FlexdynError

__version__: str

Outputs = Union[str, Sequence[str]]
"""A list of output names, or one string in the CLI's comma syntax."""

Set = Mapping[str, float]
"""Parameter values by registry name."""

def read_text(path: Union[str, PathLike[str]]) -> str:
    """An input file's text, read as flexdyn reads its own (regular files
    only, at most 64 MiB, UTF-8); raises FlexdynError(kind="input")."""

class Aircraft:
    """A loaded aircraft (immutable; ``set`` applies per call). Picklable."""

    @staticmethod
    def load(path: Union[str, PathLike[str]]) -> Aircraft:
        """Load an aircraft file (TOML or JSON); raises FlexdynError(kind="input")."""
    @staticmethod
    def loads(text: str, name: str = "<string>") -> Aircraft:
        """Parse an aircraft document (TOML or JSON text)."""
    @property
    def name(self) -> str: ...
    @property
    def units(self) -> str:
        """``"us"`` (ft, slug, lbf, s) or ``"si"``."""
    @property
    def file(self) -> str: ...
    @property
    def text(self) -> str:
        """The document (TOML or JSON text) it was loaded from."""
    def params(self) -> list[str]:
        """Registry names of every differentiable parameter, in order."""
    def values(self, names: Optional[Sequence[str]] = None) -> npt.NDArray[np.float64]:
        """Current values of ``names`` (default: every parameter)."""
    def param_units(self, names: Optional[Sequence[str]] = None) -> list[str]: ...
    def outputs(self, model: str = "elastic") -> list[str]:
        """Output names valid for ``model`` (poles; rigid/SEA derivatives)."""
    @overload
    def evaluate(
        self,
        outputs: Outputs,
        wrt: Optional[Sequence[str]] = None,
        set: Optional[Set] = None,
        model: str = "elastic",
        range: Optional[str] = None,
        hessian: Literal[False] = False,
        step: Optional[str] = None,
    ) -> Tuple[npt.NDArray[np.float64], Optional[npt.NDArray[np.float64]]]:
        """``(values (m,), jacobian (m, len(wrt)) or None)``; any failing output raises."""
    @overload
    def evaluate(
        self,
        outputs: Outputs,
        wrt: Optional[Sequence[str]] = None,
        set: Optional[Set] = None,
        model: str = "elastic",
        range: Optional[str] = None,
        hessian: Literal[True] = ...,
        step: Optional[str] = None,
    ) -> Tuple[
        npt.NDArray[np.float64],
        Optional[npt.NDArray[np.float64]],
        list[Optional[npt.NDArray[np.float64]]],
    ]:
        """Also per-output Hessians ``(len(wrt), len(wrt))``, None where they do not exist."""
    @overload
    def evaluate_batch(
        self,
        designs: Union[Sequence[Set], npt.ArrayLike],
        outputs: Outputs,
        wrt: Optional[Sequence[str]] = None,
        set: Optional[Set] = None,
        model: str = "elastic",
        range: Optional[str] = None,
        names: Optional[Sequence[str]] = None,
        errors: Literal["raise"] = "raise",
        threads: Optional[int] = None,
        step: Optional[str] = None,
    ) -> Tuple[npt.NDArray[np.float64], Optional[npt.NDArray[np.float64]]]:
        """``(values (n, m), jacobian (n, m, len(wrt)) or None)``, designs in parallel."""
    @overload
    def evaluate_batch(
        self,
        designs: Union[Sequence[Set], npt.ArrayLike],
        outputs: Outputs,
        wrt: Optional[Sequence[str]] = None,
        set: Optional[Set] = None,
        model: str = "elastic",
        range: Optional[str] = None,
        names: Optional[Sequence[str]] = None,
        errors: Literal["return"] = ...,
        threads: Optional[int] = None,
        step: Optional[str] = None,
    ) -> Tuple[
        npt.NDArray[np.float64],
        Optional[npt.NDArray[np.float64]],
        list[Tuple[int, Optional[int], FlexdynError]],
    ]:
        """Failures as ``(design, output or None, error)``; exactly those entries are NaN."""
