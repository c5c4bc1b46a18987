"""The co-simulation FMUs shipped inside this package (built by the project's CMake from the same
C++ headers as the library): ``quadsmc_closed_loop``, ``quadsmc_controller`` and ``quadsmc_plant``,
each for FMI 2.0 and FMI 3.0."""

from __future__ import annotations

import os
import shutil
from pathlib import Path
from typing import Any, Dict, List, Mapping, Tuple, Union

# QUADSMC_FMU_DIR points at another build of the same FMUs (CI uses it for sanitized builds).
FMU_DIR = Path(os.environ.get("QUADSMC_FMU_DIR") or Path(__file__).resolve().parent / "fmus")
NAMES = ("closed_loop", "controller", "plant")
_FILES: Dict[Tuple[str, int], str] = {
    ("closed_loop", 2): "quadsmc_closed_loop.fmu",
    ("controller", 2): "quadsmc_controller.fmu",
    ("plant", 2): "quadsmc_plant.fmu",
    ("closed_loop", 3): "quadsmc_closed_loop_fmi3.fmu",
    ("controller", 3): "quadsmc_controller_fmi3.fmu",
    ("plant", 3): "quadsmc_plant_fmi3.fmu",
}


def path(name: str = "closed_loop", fmi_version: int = 2) -> Path:
    """The shipped .fmu file of ``name`` ('closed_loop', 'controller', 'plant') for FMI
    ``fmi_version`` (2 or 3)."""
    if name not in NAMES:
        raise ValueError(f"name must be one of {', '.join(NAMES)} (got {name!r})")
    if isinstance(fmi_version, bool) or fmi_version not in (2, 3):
        raise ValueError(f"fmi_version must be 2 or 3 (got {fmi_version!r})")
    p = FMU_DIR / _FILES[(name, int(fmi_version))]
    if not p.is_file():
        raise FileNotFoundError(f"{p} is missing: this installation was built without FMUs (QUADSMC_BUILD_FMUS=OFF)")
    return p


def available() -> List[Path]:
    """Every shipped FMU file."""
    return [FMU_DIR / f for f in _FILES.values() if (FMU_DIR / f).is_file()]


def export(out: Union[str, Path]) -> List[Path]:
    """Copies every shipped FMU into the folder ``out``; returns the new paths."""
    dest = Path(out)
    dest.mkdir(parents=True, exist_ok=True)
    copied = []
    for src in available():
        copied.append(Path(shutil.copy2(src, dest / src.name)))
    return copied


def _description(name: str):
    import xml.etree.ElementTree as ET
    import zipfile

    with zipfile.ZipFile(path(name, 2)) as z:
        return ET.fromstring(z.read("modelDescription.xml"))


def enumerations(name: str = "closed_loop") -> Dict[str, Dict[str, int]]:
    """Per Enumeration variable of the FMU: its item names and values, e.g.
    ``{"controller": {"gftsmc": 0, "ntsmc": 1, "smc": 2, "pid": 3}, ...}``."""
    root = _description(name)
    types = {st.get("name"): {it.get("name"): int(it.get("value")) for it in st.iter("Item")}
             for st in root.iter("SimpleType")}
    out = {}
    for sv in root.iter("ScalarVariable"):
        child = next(iter(sv))
        if child.tag == "Enumeration":
            out[sv.get("name")] = types[child.get("declaredType")]
    return out


def start_values(values: Mapping[str, Any], name: str = "closed_loop") -> Dict[str, Any]:
    """``values`` with enumeration names replaced by their numbers, for importers that take
    numbers only (fmpy's ``start_values``): ``{"controller": "smc", "plant": "rigid_body"}`` →
    ``{"controller": 2, "plant": 1}``. An unknown variable or enumeration name is a ValueError naming
    the allowed ones (or the nearest variables)."""
    enums = enumerations(name)
    known = {sv.get("name") for sv in _description(name).iter("ScalarVariable")}
    out = {}
    for key, v in values.items():
        if key not in known:
            import difflib

            near = difflib.get_close_matches(key, sorted(known), n=3)
            raise ValueError(f"{name} FMU has no variable {key!r}" + (f" (did you mean {', '.join(near)}?)" if near else ""))
        if key in enums and isinstance(v, str):
            if v not in enums[key]:
                raise ValueError(f"{key} must be one of {', '.join(enums[key])} (got {v!r})")
            out[key] = enums[key][v]
        else:
            out[key] = v
    return out


def enumerations_markdown(name: str = "closed_loop") -> str:
    """A Markdown table of the FMU's enumerations and the numbers of their items (the numbers
    fmpy's ``start_values`` takes), read from its modelDescription.xml."""
    rows = ["| enumeration | values |", "|---|---|"]
    for var, items in enumerations(name).items():
        rows.append(f"| `{var}` | " + ", ".join(f"{v} `{k}`" for k, v in items.items()) + " |")
    return "\n".join(rows)


def variables_markdown(name: str = "closed_loop", causalities=("parameter", "input", "output")) -> str:
    """A Markdown table of the FMU's variables of the given causalities, read from its
    modelDescription.xml (which the build writes from the variable table the FMU code uses);
    enumerations list their values."""
    root = _description(name)
    enums = enumerations(name)
    rows = ["| name | causality | type | unit | start | description |", "|---|---|---|---|---|---|"]
    for sv in root.iter("ScalarVariable"):
        if sv.get("causality") not in causalities:
            continue
        child = next(iter(sv))
        kind = child.tag
        if kind == "Enumeration":
            kind += " (" + ", ".join(f"{v} = {k}" for k, v in enums[sv.get("name")].items()) + ")"
        rows.append(f"| `{sv.get('name')}` | {sv.get('causality')} | {kind} | {child.get('unit', '')} | "
                    f"{child.get('start', '')} | {sv.get('description', '')} |")
    return "\n".join(rows)
