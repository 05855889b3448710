"""Command-line glue of ``eo-reference convert`` and ``eo-reference conventions profiles``."""

from __future__ import annotations

from .output import render


def add_arguments(p) -> None:
    p.add_argument("--from", dest="source", required=True, help="source profile (see `eo-reference conventions profiles`)")
    p.add_argument("--to", dest="target", required=True, help="target profile")
    p.add_argument("--rotation", nargs="+", required=True, metavar="V",
                   help="the source's rotation: 3 angles, 9 matrix entries by rows, 3 rotation-vector or 4 quaternion components")
    p.add_argument("--position", nargs=3, required=True, metavar="V", help="camera centre or translation, as the source gives it")
    p.add_argument("--unit", choices=["dms", "deg", "rad", "gon"], default=None, help="unit of the source angles (default: the profile's)")
    p.add_argument("--explain", action="store_true", help="print the chain of matrices")


def run(args):
    from .convert import convert, render_text

    result = convert(args.source, args.target, args.rotation, args.position, args.unit, args.digits, args.explain)
    return render(result), render_text(result)


def list_profiles():
    from .profiles import profiles

    data = list(profiles().values())
    text = "\n".join(f"{p['name']:26s} {p['representation']:16s} {', '.join(p.get('angles', [])) or '-':18s} "
                     f"{p['maps']:15s} {p['position']:12s} {p['title']}" for p in data)
    return data, text
