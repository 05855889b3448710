"""Figures (``--figure out.svg|png``) of the paper's geometry and of resection residuals (matplotlib).

Conventions
-----------
* Drawing only: coordinates are computed by the oracle (mpf), then turned into plotting numbers
  by :func:`_n` (micrometre-rounded, through an integer); nothing drawn feeds a computation.
* The plan is drawn in the geodetic habit of the paper: X_Y up, Y_Y to the right, so direction
  angles (γ, γ_Y, α) turn clockwise from X_Y as a horizontal circle reads.
* Every named element carries a ``gid`` (kept as the ``id`` of its group in SVG), so tests and
  readers find it without looking at pixels: station, S, N, facade, control-<id>, residual-<id>,
  X_Y-axis, Y-axis, line-of-sight, optical-axis, angle-gamma, angle-gamma_Y, angle-gamma_YV,
  angle-alpha, angle-nu, angle-omega, angle-kappa, camera-x, camera-z, image-point-<id>,
  image-residual-<id>.
* matplotlib is the optional extra ``figures``; without it ``--figure`` is refused (``missing-extra``).
"""

from __future__ import annotations

import mpmath
from mpmath import mp

from .catalogue import Catalogue
from .errors import EOError
from .precision import working_precision

GIDS_TACHEOMETER = ("station", "S", "N", "facade", "X_Y-axis", "Y-axis", "line-of-sight", "optical-axis",
                    "angle-gamma", "angle-gamma_Y", "angle-gamma_YV", "angle-alpha", "angle-nu", "angle-omega",
                    "angle-kappa", "camera-x", "camera-z")


def _n(x) -> object:
    """A plotting number: x (mpf, or decimal text) rounded to 1e-6 through an integer (drawing only)."""
    return int(mpmath.nint(mpmath.mpf(x) * 10**6)) / 10**6


def _pyplot():
    try:
        import matplotlib
    except ImportError:
        raise EOError("missing-extra", "--figure needs matplotlib: pip install 'eo-reference[figures]'") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path) -> None:
    import io

    from .output import write_atomic

    if path.suffix.lower() == ".svg":
        import matplotlib

        matplotlib.rcParams["svg.hashsalt"] = "eo-reference"
        buf = io.StringIO()
        fig.savefig(buf, format="svg", metadata={"Date": None})
    else:
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=120, metadata={"Software": None})
    write_atomic(path, buf.getvalue())


def _dir(theta, r=1):
    """Plan vector (u = Y_Y, v = X_Y) of a direction angle θ (radians, clockwise from X_Y)."""
    return r * mpmath.sin(theta), r * mpmath.cos(theta)


def _arrow(ax, tail, head, label, colour, gid):
    """An arrow tail → head (plot numbers) with its label at the head; the group carries ``gid``."""
    a = ax.annotate("", xy=head, xytext=tail, arrowprops={"arrowstyle": "->", "color": colour}, annotation_clip=False)
    a.arrow_patch.set_gid(gid)      # an empty annotation draws only its arrow
    ax.text(head[0], head[1], " " + label, color=colour, fontsize=9)
    return a


def _arc(ax, centre, t1, t2, r, gid, label, color):
    steps = 40
    pts = [(centre[0] + r * mpmath.sin(t1 + (t2 - t1) * k / steps), centre[1] + r * mpmath.cos(t1 + (t2 - t1) * k / steps))
           for k in range(steps + 1)]
    line, = ax.plot([_n(p[0]) for p in pts], [_n(p[1]) for p in pts], color=color, lw=1)
    line.set_gid(gid)
    mid = t1 + (t2 - t1) / 2
    ax.annotate(label, (_n(centre[0] + mpmath.mpf("1.12") * r * mpmath.sin(mid)), _n(centre[1] + mpmath.mpf("1.12") * r * mpmath.cos(mid))),
                color=color, fontsize=8, ha="center", va="center")


def tacheometer_figure(case, path, lang: str = "en") -> list[str]:
    """Plan, elevation and camera frame of a tacheometer case; returns the gids drawn."""
    from . import tacheometer
    from .angles import parse_dms  # noqa: F401  (kept for symmetry of imports)

    plt = _pyplot()
    cat = Catalogue(lang)
    with working_precision(30):
        res = tacheometer.solve(case)
        S = [res["camera_centre"][k] for k in "XYZ"]
        N = [res["nadir"][k] for k in "XYZ"]
        I = [mpmath.mpf(v.numerator) / v.denominator for v in case.station]
        gamma = case.horizontal_angle.radians()
        gY = res["gamma_Y"]["rad"]
        alpha = res["alpha"]["rad"]
        nu, omega, kappa = res["nu"]["rad"], res["omega"]["rad"], res["kappa"]["rad"]
        A, B = res["plane"]["A"], res["plane"]["B"]
        pts = [(pid, [mpmath.mpf(c.numerator) / c.denominator for c in xyz]) for pid, xyz in case.control_points]
        l = res["distance"]
        fig, axes = plt.subplots(1, 3, figsize=(15, _n("5.6")), gridspec_kw={"width_ratios": [_n("1.6"), 1, 1]})
        ax = axes[0]
        ax.set_title(cat.t("fig.plan"), fontsize=10)
        # façade trace: the plane's horizontal direction through N
        along = (B, -A)
        half = max(mpmath.sqrt((p[0] - N[0]) ** 2 + (p[1] - N[1]) ** 2) for _, p in pts) * mpmath.mpf("1.2")
        ends = [(N[0] + s * half * along[0], N[1] + s * half * along[1]) for s in (-1, 1)]
        line, = ax.plot([_n(e[1]) for e in ends], [_n(e[0]) for e in ends], color="0.4", lw=2, label=cat.t("fig.facade"))
        line.set_gid("facade")
        scale = l / 10 / max(abs(v) for v in res["plane"]["residuals"].values())
        for pid, p in pts:
            m = ax.scatter([_n(p[1])], [_n(p[0])], color="tab:blue", s=18, zorder=3)
            m.set_gid(f"control-{pid}")
            ax.annotate(pid, (_n(p[1]), _n(p[0])), fontsize=8, xytext=(3, 3), textcoords="offset points")
            r = res["plane"]["residuals"][pid] * scale
            arrow = ax.annotate("", xy=(_n(p[1] - B * r), _n(p[0] - A * r)), xytext=(_n(p[1]), _n(p[0])),
                                arrowprops={"arrowstyle": "->", "color": "tab:red"}, annotation_clip=False)
            arrow.arrow_patch.set_gid(f"residual-{pid}")
        ax.annotate(cat.t("fig.residual_scale", k=cat.num(scale, 0)), (_n("0.02"), _n("0.02")), xycoords="axes fraction", fontsize=8,
                    color="tab:red")
        # S lies a few cm from the station: its label goes above left, the station's below right
        for gid, P, label, colour, offset in (("station", I, cat.t("fig.station"), "k", (4, -10)), ("S", S, "S", "tab:green", (-10, 4)),
                                              ("N", N, "N", "tab:purple", (4, -10))):
            m = ax.scatter([_n(P[1])], [_n(P[0])], color=colour, s=30, zorder=4, marker="^" if gid == "station" else "o")
            m.set_gid(gid)
            ax.annotate(label, (_n(P[1]), _n(P[0])), fontsize=9, xytext=offset, textcoords="offset points", color=colour)
        R = l * mpmath.mpf("0.35")
        for gid, theta, length, label, colour in (("X_Y-axis", mpmath.mpf(0), R * mpmath.mpf("1.3"), "$X_Y$", "k"),
                                                  ("Y-axis", gY, l * mpmath.mpf("1.15"), "Y", "tab:purple"),
                                                  ("line-of-sight", gamma, l * mpmath.mpf("1.05"), "V′", "tab:orange"),
                                                  ("optical-axis", gY + alpha, l * mpmath.mpf("0.75"), cat.t("fig.optical"), "tab:green")):
            du, dv = _dir(theta, length)
            _arrow(ax, (_n(S[1]), _n(S[0])), (_n(S[1] + du), _n(S[0] + dv)), label, colour, gid)
        centre = (S[1], S[0])
        _arc(ax, centre, 0, gamma, R * mpmath.mpf("0.5"), "angle-gamma", "γ", "tab:orange")
        _arc(ax, centre, 0, gY, R * mpmath.mpf("0.7"), "angle-gamma_Y", r"$\gamma_Y$", "tab:purple")
        yv = (gamma - gY) % (2 * mp.pi)
        _arc(ax, centre, gY, gY + yv, R * mpmath.mpf("0.9"), "angle-gamma_YV", r"$\gamma_{Y-V}$", "tab:brown")
        _arc(ax, centre, gY, gY + alpha, R * mpmath.mpf("1.1"), "angle-alpha", "α", "tab:green")
        ax.set_aspect("equal")
        ax.set_xlabel("$Y_Y$, " + cat.t("unit.m"))     # mathtext: subscripts, not literal underscores
        ax.set_ylabel("$X_Y$, " + cat.t("unit.m"))
        ax.legend(loc="lower right", fontsize=8)

        ax = axes[1]
        ax.set_title(cat.t("fig.elevation"), fontsize=10)
        L = l
        h, = ax.plot([0, _n(L)], [0, 0], color="0.5", lw=1)
        h.set_gid("horizontal")
        for gid, ang, length, label, colour in (("line-of-sight-elevation", nu, L, "V", "tab:orange"),
                                                ("optical-axis-elevation", omega, L * mpmath.mpf("0.7"), cat.t("fig.optical"),
                                                 "tab:green")):
            _arrow(ax, (0, 0), (_n(length * mpmath.cos(ang)), _n(length * mpmath.sin(ang))), label, colour, gid)
        for gid, t1, t2, r, label, colour in (("angle-nu", 0, nu, L * mpmath.mpf("0.6"), "ν", "tab:orange"),
                                              ("angle-omega", 0, omega, L * mpmath.mpf("0.4"), "ω", "tab:green")):
            ts = [t1 + (t2 - t1) * k / 30 for k in range(31)]
            line, = ax.plot([_n(r * mpmath.cos(t)) for t in ts], [_n(r * mpmath.sin(t)) for t in ts], color=colour, lw=1)
            line.set_gid(gid)
            ax.annotate(label, (_n(r * mpmath.mpf("1.08") * mpmath.cos(t2 / 2)), _n(r * mpmath.mpf("1.08") * mpmath.sin(t2 / 2))), color=colour, fontsize=9)
        s = ax.scatter([0], [0], color="tab:green", s=30)
        s.set_gid("S-elevation")
        top = L * max(mpmath.sin(nu), mpmath.sin(omega), mpmath.mpf(0)) * mpmath.mpf("1.2")
        bottom = L * min(mpmath.sin(nu), mpmath.sin(omega), mpmath.mpf(0)) * mpmath.mpf("1.2")
        ax.set_xlim(_n(-L / 20), _n(L * mpmath.mpf("1.15")))
        ax.set_ylim(_n(bottom - L / 20), _n(top + L / 20))
        ax.set_aspect("equal")
        ax.set_xlabel(cat.t("fig.horizontal_distance"))

        ax = axes[2]
        ax.set_title(cat.t("fig.camera"), fontsize=10)
        trace, = ax.plot([-1, 1], [0, 0], color="0.5", lw=1, ls="--", label=cat.t("fig.trace"))
        trace.set_gid("horizontal-trace")
        exag = 10 if abs(kappa) < mp.pi / 36 else 1
        k = kappa * exag
        for gid, vec, label, colour in (("camera-x", (mpmath.cos(k), mpmath.sin(k)), "x", "tab:red"),
                                        ("camera-z", (-mpmath.sin(k), mpmath.cos(k)), "z", "tab:blue")):
            _arrow(ax, (0, 0), (_n(vec[0]), _n(vec[1])), label, colour, gid)
        ts = [k * j / 30 for j in range(31)]
        line, = ax.plot([_n(mpmath.mpf("0.6") * mpmath.cos(t)) for t in ts], [_n(mpmath.mpf("0.6") * mpmath.sin(t)) for t in ts],
                        color="tab:red", lw=1)
        line.set_gid("angle-kappa")
        ax.annotate(cat.t("fig.kappa", k=cat.dms(kappa * 180 / mp.pi, 1), x=exag), (_n("0.02"), _n("0.02")), xycoords="axes fraction",
                    fontsize=8)
        ax.annotate(cat.t("fig.angles", a=cat.dms(alpha * 180 / mp.pi, 2), w=cat.dms(omega * 180 / mp.pi, 1)),
                    (_n("0.02"), _n("0.1")), xycoords="axes fraction", fontsize=8)
        ax.set_xlim(-_n("1.2"), _n("1.2"))
        ax.set_ylim(-_n("1.2"), _n("1.2"))
        ax.set_aspect("equal")
        ax.legend(loc="upper center", bbox_to_anchor=(_n("0.5"), -_n("0.08")), fontsize=8)   # below the tick labels, clear of the κ text
        fig.tight_layout()
    _save(fig, path)
    plt.close(fig)
    return list(GIDS_TACHEOMETER) + [f"control-{pid}" for pid, _ in pts] + [f"residual-{pid}" for pid, _ in pts]


def resection_figure(case, data: dict, path, lang: str = "en", image_unit: str | None = None) -> list[str]:
    """Image plane of a resection: the measured points and their residual vectors (scaled); the axes in the case's
    ``image_unit`` (mm and m in the language's spelling; "image units" when the case names none)."""
    from .numbers import parse_decimal

    plt = _pyplot()
    cat = Catalogue(lang)
    fig, ax = plt.subplots(figsize=(_n("6.4"), 6))
    gids = []
    with working_precision(30):
        obs = {p.id: [mpmath.mpf(v.numerator) / v.denominator for v in p.image] for p in case.points}
        res = {k: (mpmath.mpf(parse_decimal(v["vx"]).numerator) / parse_decimal(v["vx"]).denominator,
                   mpmath.mpf(parse_decimal(v["vy"]).numerator) / parse_decimal(v["vy"]).denominator)
               for k, v in data["residuals"].items()}
        extent = max(abs(c) for xy in obs.values() for c in xy)
        biggest = max([mpmath.sqrt(vx * vx + vy * vy) for vx, vy in res.values()] + [mpmath.mpf(10) ** -30])
        scale = extent / 5 / biggest
        for pid, (x, y) in obs.items():
            m = ax.scatter([_n(x)], [_n(y)], color="tab:blue", s=20)
            m.set_gid(f"image-point-{pid}")
            gids.append(f"image-point-{pid}")
            ax.annotate(pid, (_n(x), _n(y)), xytext=(3, 3), textcoords="offset points", fontsize=8)
            vx, vy = res[pid]
            a = ax.annotate("", xy=(_n(x + vx * scale), _n(y + vy * scale)), xytext=(_n(x), _n(y)),
                            arrowprops={"arrowstyle": "->", "color": "tab:red"}, annotation_clip=False)
            a.arrow_patch.set_gid(f"image-residual-{pid}")
            gids.append(f"image-residual-{pid}")
        heads = [(x + res[pid][0] * scale, y + res[pid][1] * scale) for pid, (x, y) in obs.items()]
        xs = [_n(v) for pid, (x, y) in obs.items() for v in (x,)] + [_n(h[0]) for h in heads]
        ys = [_n(v) for pid, (x, y) in obs.items() for v in (y,)] + [_n(h[1]) for h in heads]
        ax.scatter(xs, ys, s=0)          # invisible: the limits take in every arrow head
        pp = ax.scatter([0], [0], marker="+", color="k", s=60)
        pp.set_gid("principal-point")
        ax.set_title(cat.t("fig.resection", k=cat.sig(scale, 3)), fontsize=10)
        ax.set_aspect("equal")
        unit = cat.t(f"unit.{image_unit}") if image_unit in ("mm", "m") else image_unit or cat.t("unit.image")
        ax.set_xlabel(f"x, {unit}")
        ax.set_ylabel(f"y, {unit}")
        fig.tight_layout()
    _save(fig, path)
    plt.close(fig)
    return gids + ["principal-point"]


def report_section() -> str:
    """The REPORT.md section on the figures of image 357 (docs/figures/, drawn by ``--figure``)."""
    return "\n".join([
        "### Figures of image No. 357",
        "",
        "Drawn by `eo-reference solve tacheometer --input examples/tacheometer-357.json --figure docs/figures/image-357.svg`"
        " (add `--lang ru` for the Russian labels): the plan in the conditional system (station I, the façade plane's"
        " trace, the control points with their discrepancies from the plane magnified, S, N, the Y axis, the line of sight"
        " and the optical axis, the angles γ, γ_Y, γ_(Y−V), α), the vertical plane of the line of sight (ν, ω) and the"
        " image frame (the roll κ, magnified).",
        "",
        "![Image 357: plan, elevation and image frame](docs/figures/image-357.svg)",
        "",
        "Russian labels: [docs/figures/image-357-ru.svg](docs/figures/image-357-ru.svg); resection residuals of the"
        " worked aerial example: [docs/figures/resection-aerial.svg](docs/figures/resection-aerial.svg).",
    ])
