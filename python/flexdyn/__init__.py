"""flexdyn from Python: values and exact derivatives of flight-dynamics and
aeroelastic outputs (poles, residues, flutter speed, KS damping, ...) of a
flexible aircraft, for SciPy, OpenMDAO and Dask.

>>> import flexdyn
>>> ac = flexdyn.Aircraft.load("studies/maewing2.toml")
>>> values, jac = ac.evaluate(["short_period.zeta", "flutter.speed"],
...                           wrt=["modes[0].frequency_hz", "mass.iyy"],
...                           range="30kt..150kt")

Submodules: :mod:`flexdyn.openmdao` (``FlexdynComp``), :mod:`flexdyn.uq`
(Monte-Carlo on Dask: ``python -m flexdyn.uq STUDY``).
"""

from ._errors import FlexdynError
from ._flexdyn import Aircraft, __version__

load = Aircraft.load

__all__ = ["Aircraft", "FlexdynError", "load", "__version__"]
