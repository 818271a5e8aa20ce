"""Text of one solved scenario (`xcheck solve`): its reference as plain data (the attitude
as DCM, MRP and scalar-first quaternion, psi, the solution spaces, the requirements' cosines
and margins) and as readable text, angles also in degrees.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from comparisons import frames, metrics


def describe(sc: Any, solution: Any) -> dict[str, Any]:
    """The reference of a solved scenario as plain data (attitude three ways, metrics)."""
    RN = np.asarray(solution.RN)
    m = metrics.evaluate(sc, RN, solution.alpha)
    return {
        "scenario": sc.name,
        "order": list(sc.order),
        "RN": RN.tolist(),
        "sigma_RN": frames.dcm_to_mrp(RN).tolist(),
        "q_RN": frames.dcm_to_quat(RN).tolist(),
        "psi_rad": solution.psi,
        "alpha_rad": solution.alpha,
        "spaces": solution.spaces,
        "requirements": [
            {k: d[k] for k in ("kind", "cosine", "violation", "margin_rad") if k in d}
            | {"holds": d["violation"] <= sc.tolerances.violation}
            for d in m["requirements"]
        ],
        "incidence_rad": m["incidence_rad"],
        "slew_rad": m["slew_rad"],
        "case": solution.extra.get("case"),
    }


def format_reference(d: dict[str, Any]) -> str:
    """Readable text of `describe`'s output (angles also in degrees)."""
    def deg(x: float | None) -> str:
        return "-" if x is None else f"{x:.9g} rad ({math.degrees(x):.6g} deg)"

    def vec(v: Sequence[float]) -> str:
        return "[" + ", ".join(f"{x: .12f}" for x in v) + "]"

    lines = [f"scenario  {d['scenario']}  (priority: {' > '.join(d['order'])})"]
    if d["case"] is not None:
        case = d["case"]
        lines.append("branches  " + (" > ".join(map(str, case)) if isinstance(case, list)
                                     else str(case)))
    lines.append("RN        " + "\n          ".join(vec(row) for row in d["RN"]))
    lines += [f"sigma_RN  {vec(d['sigma_RN'])}", f"q_RN      {vec(d['q_RN'])}  (scalar first)",
              f"psi       {deg(d['psi_rad'])}", f"alpha     {deg(d['alpha_rad'])}",
              f"incidence {deg(d['incidence_rad'])}", f"slew      {deg(d['slew_rad'])}"]
    if d["spaces"]:
        for i, arcs in enumerate(d["spaces"], start=1):
            text = ", ".join(f"[{lo:.6f}, {hi:.6f}]" for lo, hi in arcs) or "(empty)"
            lines.append(f"space {i}   {text}")
    lines.append("requirement  cosine           violation   margin (deg)  holds")
    for r in d["requirements"]:
        margin = r.get("margin_rad")
        m = "-" if margin is None else f"{math.degrees(margin):.6g}"
        lines.append(f"{r['kind']:<12} {r['cosine']: .12f}  {r['violation']:.3e}   {m:<13} "
                     f"{'yes' if r['holds'] else 'NO'}")
    return "\n".join(lines)
