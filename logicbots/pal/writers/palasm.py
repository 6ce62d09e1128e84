"""PALASM ``.pds`` source: ``/`` NOT, ``*`` AND, ``+`` OR, ``:=`` registered."""

from __future__ import annotations

from ..fit import Fit
from .names import chip_names, pin_names, pin_uses, product_text


def write_palasm(fit: Fit) -> str:
    """PALASM source for ``fit``: declarations, one PIN line per used pin, equations."""
    pins = pin_names(fit)
    names = chip_names(fit)
    d = fit.design
    dev = fit.device
    lines = [
        "TITLE    " + d.name,
        "PATTERN  logicbots",
        "REVISION 1",
        "AUTHOR   logicbots",
        "COMPANY  logicbots",
        "DATE     none",
        "",
        f"CHIP {_chip_name(d.name)} {dev.name}",
        "",
        f"; logicbots export-pal of '{d.name}' ({d.source_file})",
        "",
        "PIN " + str(dev.gnd_pin) + " GND",
        "PIN " + str(dev.vcc_pin) + " VCC",
    ]
    if d.registers:
        lines.append(f"PIN {dev.clock_pin} CLK")
        if fit.mode == "registered":
            lines.append(f"PIN {dev.oe_pin} OE")
    roles = {c.signal: c for c in fit.cells if c.role in ("comb", "reg")}
    for use, others in pin_uses(fit):
        cell = roles.get(use.signal)
        kind = "REGISTERED" if cell is not None and cell.role == "reg" else "COMBINATORIAL"
        also = "".join(f", output {n}" for n in others)
        lines.append(f"PIN {use.pin} {names[use.signal]} {kind} ; {use.signal}{also}")
    lines += ["", "EQUATIONS", ""]
    for cell in fit.cells:
        if cell.role not in ("comb", "reg"):
            continue
        lhs = ("" if cell.active_high else "/") + names[cell.signal]
        op = ":=" if cell.role == "reg" else "="
        if not cell.products:
            lines.append(f"{lhs} {op} GND")
        else:
            terms = [product_text(p, pins, "*", "/", "VCC") for p in cell.products]
            pad = " " * (len(lhs) + len(op) + 1)
            lines.append(f"{lhs} {op} {terms[0]}")
            lines.extend(f"{pad}+ {t}" for t in terms[1:])
        lines.append("")
    return "\n".join(lines).rstrip("\n") + "\n"


def _chip_name(name: str) -> str:
    return "".join(ch for ch in name if ch.isalnum() or ch == "_") or "chip"
