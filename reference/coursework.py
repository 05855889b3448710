"""Coursework glue of the command line: ``--steps`` and ``--figure`` for solve, resect, rotation, project.

cli.py keeps only its parser lines and one call per command; what the options do lives here.
"""

from __future__ import annotations

from . import steps


def _figure(args, draw, *parts) -> dict:
    if getattr(args, "figure", None) is None:
        return {}
    from . import figures

    written = draw(args.figure, *parts, lang=args.lang)
    return {"figure": {"path": str(args.figure), "elements": written}}


def solve_extras(args, case, data: dict, text: str):
    data, text = steps.attach(args, data, text, lambda r: steps.tacheometer_steps(case, args.lang, r))
    extra = _figure(args, _draw_tacheometer, case)
    if extra:
        text += f"\nfigure: {args.figure}"
    return {**data, **extra}, text


def _draw_tacheometer(path, case, lang):
    from . import figures

    return figures.tacheometer_figure(case, path, lang)


def resect_extras(args, case, data: dict, text: str):
    from . import resection_steps

    from . import casefile

    raw = casefile.read_json(args.input)
    units = (raw.get("image_unit"), raw.get("object_unit"))
    data, text = steps.attach(args, data, text,
                              lambda r: resection_steps.resection_steps(case, args.method, args.lang, r, data, units))
    extra = _figure(args, _draw_resection, case, data, units[0])
    if extra:
        text += f"\nfigure: {args.figure}"
    return {**data, **extra}, text


def _draw_resection(path, case, data, image_unit, lang):
    from . import figures

    return figures.resection_figure(case, data, path, lang, image_unit)



def rotation_extras(args, data: dict, text: str):
    from . import rotation_steps
    from .angles import parse_angle
    from .numbers import parse_decimal

    def build(rounding):
        if args.angles is not None:
            angles = [parse_angle(t, args.unit, f"--angles[{i}]") for i, t in enumerate(args.angles)]
            return rotation_steps.rotation_steps(args.convention, angles=angles, lang=args.lang, rounding=rounding)
        entries = [parse_decimal(t, f"--matrix[{i}]") for i, t in enumerate(args.matrix)]
        return rotation_steps.rotation_steps(args.convention, matrix=entries, tolerance=parse_decimal(args.tolerance, "--tolerance"),
                                             lang=args.lang, rounding=rounding)

    return steps.attach(args, data, text, build)
