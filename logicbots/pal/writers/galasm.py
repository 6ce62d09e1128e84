"""GALasm 2.1 ``.pld`` source, written so GALasm assembles exactly our fuse map.

Line 1 is the device, line 2 the signature (the design name's first 8
characters), then the pins in package order, the equations (products in the
order of the fuse rows; ``/`` on the left for an active-low output, ``.R``
for a register), and ``DESCRIPTION``.
"""

from __future__ import annotations

from ..fit import Fit
from ..fusemap import signature_text
from .names import chip_names, pin_names, product_text


def write_galasm(fit: Fit) -> str:
    """GALasm 2.1 source that assembles to :func:`~logicbots.pal.fusemap.fuses` of ``fit``."""
    if fit.device.name == "PAL16L8":
        raise ValueError("GALasm does not assemble for the PAL16L8 (use the CUPL or PALASM file)")
    dev = fit.device
    pins = pin_names(fit)
    names = chip_names(fit)
    half = dev.n_pins // 2
    lines = [dev.name, signature_text(fit.design.name), ""]
    lines.append(" ".join(f"{pins[p]:<8}" for p in range(1, half + 1)).rstrip())
    lines.append(" ".join(f"{pins[p]:<8}" for p in range(half + 1, dev.n_pins + 1)).rstrip())
    lines.append("")
    for cell in fit.cells:
        if cell.role not in ("comb", "reg"):
            continue
        lhs = ("" if cell.active_high else "/") + names[cell.signal] + (".R" if cell.role == "reg" else "")
        if not cell.products:
            lines.append(f"{lhs} = GND")
        else:
            terms = [product_text(p, pins, "*", "/", "VCC") for p in cell.products]
            pad = " " * (len(lhs) + 1)
            lines.append(f"{lhs} = {terms[0]}")
            lines.extend(f"{pad}+ {t}" for t in terms[1:])
        lines.append("")
    lines.append("DESCRIPTION")
    lines.append("")
    lines += _description(fit, names)
    return "\n".join(lines) + "\n"


def _description(fit: Fit, names: dict[str, str]) -> list[str]:
    out = [f"logicbots export-pal of '{fit.design.name}' ({fit.design.source_file})"]
    if fit.mode:
        out.append(f"{fit.device.name} {fit.mode} mode.")
    out.append("Chip names of the netlist signals:")
    for use in fit.pins:
        extra = " (pin holds the complement: power-up value)" if use.inverted else ""
        if use.how.startswith("pin of register"):
            extra = f" (output: the {use.how})"
        out.append(f"  pin {use.pin:>2}  {names[use.signal]:<8} = {use.signal}{extra}")
    return out
