"""FlexdynComp in OpenMDAO: check_partials on pole, residue and
flutter-speed outputs; list aliases; the flutter-margin problem with
ScipyOptimizeDriver lands on the SciPy optimum (test_scipy.py)."""

import numpy as np
import openmdao.api as om
import pytest
from openmdao.utils.assert_utils import assert_check_partials

import flexdyn
from flexdyn.openmdao import FlexdynAnalysisError, FlexdynComp, alias

from conftest import FPS_PER_KT
import flutter_margin


def test_check_partials_poles_residue_flutter(maewing2):
    prob = om.Problem()
    prob.model.add_subsystem(
        "fd",
        FlexdynComp(
            aircraft=maewing2,
            inputs={
                "f1": "modes[0].frequency_hz",
                "iyy": "mass.iyy",
                "cl_eta": "modes[0].CL_eta",
                "cl_d4": "controls[3].CL",
                "cm_alpha": "rigid.CM_alpha",
            },
            outputs={
                "zeta_sp": "short_period.zeta",
                "wn_ae1": "aeroelastic_1.wn",
                "res": "residue(q,delta_4,aeroelastic_1)",
                "vf": "flutter.speed",
            },
            range="30kt..150kt",
        ),
        promotes=["*"],
    )
    prob.setup()
    prob.run_model()
    assert abs(prob.get_val("vf")[0] / FPS_PER_KT - 65.73) < 0.01
    # Central differences with a relative step 3e-4: truncation ~1e-7
    # relative; round-off of the eigenvalues (||A|| ~ 1e6, so ~1e-10
    # absolute) and the Newton convergence of the crossing speed (~1e-8
    # ft/s) divided by the step stay below ~1e-6 relative (measured worst
    # 8e-7: flutter.speed wrt rigid.CM_alpha; smaller steps are worse, 1e-5
    # gives 1.5e-5). So 1e-5 relative / 1e-8 absolute checks every declared
    # partial (5 x 4, including the exact zeros of controls[3].CL on
    # eigenvalue outputs) while a wrong partial is off by O(1).
    data = prob.check_partials(method="fd", form="central", step=3e-4, step_calc="rel", out_stream=None)
    partials = data["fd"]
    assert len(partials) == 20
    assert_check_partials(data, atol=1e-8, rtol=1e-5)
    # a partial that must be exactly zero (flap lift cannot reach A) and
    # one that must not (the residue does depend on the flap's B column)
    J = prob.compute_totals(of=["zeta_sp", "res"], wrt=["cl_d4"])
    assert J["zeta_sp", "cl_d4"][0, 0] == 0.0
    assert J["res", "cl_d4"][0, 0] != 0.0


def test_list_form_uses_sanitized_names(maewing2):
    comp = FlexdynComp(aircraft=maewing2, inputs=["modes[0].frequency_hz"], outputs=["short_period.zeta"])
    prob = om.Problem()
    prob.model.add_subsystem("fd", comp)
    prob.setup()
    prob.run_model()
    assert alias("modes[0].frequency_hz") == "modes_0__frequency_hz"
    z = prob.get_val("fd.short_period_zeta")[0]
    assert z == flexdyn.Aircraft.load(maewing2).evaluate(["short_period.zeta"])[0][0]
    assert prob.get_val("fd.modes_0__frequency_hz")[0] == 5.54


def test_alias_collisions_and_failures_are_errors(maewing2):
    prob = om.Problem()
    prob.model.add_subsystem("fd", FlexdynComp(aircraft=maewing2, inputs=["a.b", "a_b"], outputs=["short_period.zeta"]))
    with pytest.raises(ValueError, match="both map"):
        prob.setup()
    prob = om.Problem()
    prob.model.add_subsystem(
        "fd",
        FlexdynComp(aircraft=maewing2, inputs={"f1": "modes[0].frequency_hz"}, outputs={"vf": "flutter.speed"}, range="30kt..40kt"),
    )
    prob.setup()
    with pytest.raises(FlexdynAnalysisError) as e:
        prob.run_model()
    assert isinstance(e.value, om.AnalysisError) and isinstance(e.value, flexdyn.FlexdynError)
    assert (e.value.kind, e.value.field) == ("unavailable", "outputs[0]")


def test_scipy_optimize_driver_lands_on_the_scipy_optimum(maewing2):
    x0 = flexdyn.Aircraft.load(maewing2).values(flutter_margin.PARAMS)
    prob = om.Problem()
    m = prob.model
    m.add_subsystem(
        "fd",
        FlexdynComp(
            aircraft=maewing2,
            inputs={"f1": flutter_margin.PARAMS[0], "iyy": flutter_margin.PARAMS[1]},
            outputs={"vf": "flutter.speed", "zeta_sp": "short_period.zeta"},
            range=flutter_margin.RANGE,
        ),
        promotes=["*"],
    )
    m.add_subsystem(
        "obj",
        om.ExecComp(f"J = (f1 / {float(x0[0])!r} - 1)**2 + (iyy / {float(x0[1])!r} - 1)**2"),
        promotes=["*"],
    )
    m.set_input_defaults("f1", x0[0])
    m.set_input_defaults("iyy", x0[1])
    prob.driver = om.ScipyOptimizeDriver(optimizer="SLSQP", tol=1e-12, maxiter=100, disp=False)
    m.add_design_var("f1", lower=0.5 * x0[0], upper=2 * x0[0], ref=x0[0])
    m.add_design_var("iyy", lower=0.5 * x0[1], upper=2 * x0[1], ref=x0[1])
    m.add_objective("J")
    m.add_constraint("vf", lower=flutter_margin.VF_MIN, ref=flutter_margin.VF_MIN)
    m.add_constraint("zeta_sp", lower=flutter_margin.ZETA_MIN)
    prob.setup()
    failed = prob.run_driver()
    assert not (failed if isinstance(failed, bool) else not failed.success)
    x = np.array([prob.get_val("f1")[0], prob.get_val("iyy")[0]])
    ref = flutter_margin.solve_scipy(maewing2)
    print(f"OpenMDAO SLSQP optimum: f1 = {x[0]:.6f} Hz, iyy = {x[1]:.6f} slug ft^2, J = {prob.get_val('J')[0]:.8f}")
    # Same problem, same optimizer, same exact gradients: the two land on
    # the same point to the KKT tolerance (1e-6 relative).
    np.testing.assert_allclose(x, ref.x_phys, rtol=1e-6)
    assert abs(prob.get_val("vf")[0] - flutter_margin.VF_MIN) < 1e-6 * flutter_margin.VF_MIN
