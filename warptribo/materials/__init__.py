"""Viscoelastic material models shared by the contact and lubrication solvers.

SI units inside (Pa, s, rad/s, K); the JSON material file uses degrees Celsius.

Public API (import from ``warptribo.materials``):

* :class:`PronyModel` - generalized Maxwell model parallel to a spring, any number of
  terms: ``storage(w)``, ``loss(w)``, ``moduli(w)``, ``tan_delta(w)``, ``complex_modulus(w)``,
  ``abs_modulus(w)``, ``plane_strain(w, nu)``, ``relaxation(t)``, ``E0``, ``at_temperature(T)``,
  ``to_dict``/``from_dict``/``to_json``/``from_json``. ``w`` is angular frequency in rad/s.
* :func:`plane_strain_modulus` - E / (1 - nu^2); :func:`storage_kernel`, :func:`loss_kernel`.
* Shift functions (:mod:`.shift`): :class:`WLF` (``at_reference``, ``from_glass``),
  :class:`Arrhenius`, :class:`WLFArrhenius`, :class:`NoShift`, :func:`shift_from_dict`.
* :func:`mooney_rivlin_from_E0` - glassy C10, C01 with E0 = 6 (C10 + C01), C01/C10 = 1/4.
* Reference materials (:mod:`.reference`): :func:`standard_solid`, :func:`epdm_like`
  (synthetic EPDM-like rubber - the thesis' measured EPDM data are not available),
  :func:`isotherms` (synthetic DMA isotherms), :func:`master_curve_data`.
* Master curves (:mod:`.mastercurve`): :func:`build_master_curve`, :func:`fit_wlf`,
  :func:`fit_arrhenius`, :func:`fit_wlf_arrhenius`, :func:`plot_master_curve`.
* File format (:mod:`.io`): :func:`load_material`, :func:`save_material`.

Example::

    from warptribo.materials import epdm_like, C_to_K
    rubber = epdm_like()                        # reference temperature 25 C
    cold = rubber.at_temperature(C_to_K(-20))   # relaxation times shifted by a_T
    tan_d = cold.tan_delta(2 * np.pi * 10.0)    # at 10 Hz
"""

from .hyperelastic import mooney_rivlin_from_E0, mooney_rivlin_uniaxial, mooney_rivlin_young
from .io import load_material, save_material
from .mastercurve import (MasterCurve, build_master_curve, fit_arrhenius, fit_wlf, fit_wlf_arrhenius,
                          plot_master_curve)
from .prony import PronyModel, loss_kernel, plane_strain_modulus, storage_kernel
from .reference import Isotherms, epdm_like, isotherms, master_curve_data, standard_solid, with_excess_loss
from .shift import (KELVIN, Arrhenius, NoShift, ShiftFunction, WLF, WLFArrhenius, C_to_K, K_to_C,
                    shift_from_dict)

__all__ = [
    "PronyModel", "plane_strain_modulus", "storage_kernel", "loss_kernel",
    "ShiftFunction", "WLF", "Arrhenius", "WLFArrhenius", "NoShift", "shift_from_dict", "C_to_K", "K_to_C",
    "KELVIN", "mooney_rivlin_from_E0", "mooney_rivlin_young", "mooney_rivlin_uniaxial",
    "standard_solid", "epdm_like", "isotherms", "Isotherms", "master_curve_data", "with_excess_loss",
    "MasterCurve", "build_master_curve", "fit_wlf", "fit_arrhenius", "fit_wlf_arrhenius", "plot_master_curve",
    "load_material", "save_material",
]
