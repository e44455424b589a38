"""The JSON material file: the fitter writes it, the contact solvers read it.

Format (extra top-level keys are allowed and kept in ``PronyModel.extra``)::

    {
      "E_inf_Pa": 12.3e6,
      "terms": [{"E_Pa": 1.0e8, "tau_s": 1.0e-6}, ...],
      "T_ref_C": 25.0,
      "shift": {"type": "WLF", "C1": 7.11, "C2_K": 126.6, "T_ref_C": 25.0}
    }

``shift.type`` is one of ``none``, ``WLF`` (C1, C2_K, T_ref_C), ``Arrhenius`` (Ea_J_mol,
T_ref_C) and ``WLF_Arrhenius`` (C1_g, C2_g_K, T_g_C, optional Ea_J_mol); see
:mod:`warptribo.materials.shift`. ``terms`` may be empty. Validation raises
:class:`~warptribo.errors.InputError` with a message that starts with the offending field
(``terms[3].tau_s: ...``).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from ..errors import InputError
from .shift import KELVIN, shift_from_dict

REQUIRED = ("E_inf_Pa", "terms", "T_ref_C")


def _number(name, v, lo=None, lo_open=False):
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise InputError(f"{name}: expected a number, got {v!r}")
    v = float(v)
    if not math.isfinite(v):
        raise InputError(f"{name}: must be finite, got {v!r}")
    if lo is not None and (v < lo or (lo_open and v == lo)):
        raise InputError(f"{name}: {v!r} is out of range; allowed: {'>' if lo_open else '>='} {lo:g}")
    return v


def model_from_dict(d: dict):
    from .prony import PronyModel

    if not isinstance(d, dict):
        raise InputError(f"material: expected a JSON object, got {type(d).__name__}")
    for key in REQUIRED:
        if key not in d:
            raise InputError(f"{key}: missing; a material file needs {', '.join(REQUIRED)} (and optionally shift)")
    E_inf = _number("E_inf_Pa", d["E_inf_Pa"], lo=0.0)
    terms = d["terms"]
    if not isinstance(terms, list):
        raise InputError(f"terms: expected a list of {{\"E_Pa\": ..., \"tau_s\": ...}}, got {terms!r}")
    E, tau = [], []
    for k, t in enumerate(terms):
        if not isinstance(t, dict):
            raise InputError(f"terms[{k}]: expected an object with E_Pa and tau_s, got {t!r}")
        for key in ("E_Pa", "tau_s"):
            if key not in t:
                raise InputError(f"terms[{k}].{key}: missing")
        E.append(_number(f"terms[{k}].E_Pa", t["E_Pa"], lo=0.0))
        tau.append(_number(f"terms[{k}].tau_s", t["tau_s"], lo=0.0, lo_open=True))
    T_ref_C = _number("T_ref_C", d["T_ref_C"], lo=-KELVIN, lo_open=True)
    shift = shift_from_dict(d.get("shift"))
    extra = {k: v for k, v in d.items() if k not in REQUIRED + ("shift",)}
    return PronyModel(E_inf, E, tau, T_ref_C + KELVIN, shift, extra)


def model_to_dict(m) -> dict:
    out = {"E_inf_Pa": float(m.E_inf),
           "terms": [{"E_Pa": float(e), "tau_s": float(t)} for e, t in zip(m.E, m.tau)],
           "T_ref_C": float(m.T_ref - KELVIN),
           "shift": m.shift.to_dict()}
    for k, v in m.extra.items():
        if k not in out:
            out[k] = v
    return out


def dumps(m) -> str:
    return json.dumps(model_to_dict(m), indent=1) + "\n"


def loads(text: str):
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(f"material: not valid JSON ({exc})") from exc
    return model_from_dict(data)


def load_material(path):
    """Read a material JSON file into a :class:`~warptribo.materials.prony.PronyModel`."""
    p = Path(path)
    if not p.is_file():
        raise InputError(f"material: file {str(p)!r} not found")
    try:
        return loads(p.read_text())
    except InputError as exc:
        raise InputError(f"{exc} (in {p})") from exc


def save_material(m, path) -> Path:
    """Write a model as a material JSON file (atomically)."""
    from ..results import write_json

    p = Path(path)
    if p.parent and not p.parent.exists():
        p.parent.mkdir(parents=True, exist_ok=True)
    write_json(p, model_to_dict(m))
    return p
