"""Collinearity for every camera convention: object → image, image → object, Jacobians.

Conventions
-----------
* R = object ← camera of the convention (derivations.conventions.object_from_camera).
* The camera-frame vector of an image point is the convention's layout of
  (x − x0, y − y0, depth_sign·f): for the aerial conventions (x − x0, y − y0, −f) (lecture Q4,
  "z = −f" for the negative), for photo-theodolite (x − x0, f, z − z0).
* Collinearity (lecture Q5, R = N·r): P − S = N·R·r.  Object → image:
  v = Rᵀ(P − S), x = x0 + depth_sign·f·v_ξ/v_depth, y = y0 + depth_sign·f·v_η/v_depth.
  Image → object on the plane P_k = c (k = Z for aerial, Y for terrestrial):
  P = S + (c − S_k)/d_k · d with d = R·r.
* Jacobian ``image_D_params``: ∂(x, y)/∂(X_S, Y_S, Z_S, t1, t2, t3, f, x0, y0, X, Y, Z), 2 × 12,
  by SymPy differentiation of the forward form (lecture Q8's coefficients).
* Camera-frame increment ``image_D_increment`` (numpy twin only, for the batch float64 resection):
  the image as a function of the camera-frame vector v = Rᵀ(P − S), and its Jacobian in a
  translation t and a small rotation w, both in the camera frame, at t = w = 0: the pose
  (S + R·t, R·exp([w]×)) sees the point at v' = exp(−[w]×)(v − t), and to first order
  v' = (I − [w]×)(v − t), so ∂/∂(t, w) at 0 are those of that linear form (SymPy differentiation).
  ``image_of_camera`` (numpy twin only): the same image without the Jacobian (scoring starts, costs).
  ``increment_D_angles`` (numpy twin only): the camera-frame rotation rate per unit change of each
  angle, the columns w_k = vee(Rᵀ·∂R/∂t_k) (Rᵀ∂R/∂t_k is skew: R(t + dt) = R(I + [Σ w_k dt_k]×) to
  first order); with t = Rᵀ·dS, the normal matrix in (X_S, Y_S, Z_S, angles) is Jᵀ·N·J for
  J = diag(Rᵀ, [w_1 w_2 w_3]).
* Horizontal image (lecture Q6): the point of the tilted image (relative to its principal
  point) carried to the image of the same bundle with all angles 0:
  x⁰ = depth_sign·f·d_ξ/d_depth, y⁰ = depth_sign·f·d_η/d_depth.
"""

from __future__ import annotations

import functools

import sympy as sp

from .conventions import REGISTRY, object_from_camera, py_name, t1, t2, t3

XS, YS, ZS, f, x0, y0, X, Y, Z = sp.symbols("XS YS ZS f x0 y0 X Y Z", real=True)
x, y, c = sp.symbols("x y c", real=True)
PARAMS = (XS, YS, ZS, t1, t2, t3, f, x0, y0, X, Y, Z)
PARAM_NAMES = ("X_S", "Y_S", "Z_S", "angle1", "angle2", "angle3", "f", "x0", "y0", "X", "Y", "Z")

CAMERA_CONVENTIONS = tuple(n for n, conv in REGISTRY.items() if conv.image is not None)


@functools.cache   # derived once per process (functions, markdown and the audit reuse it)
def camera_vector(name: str, xi: sp.Expr, eta: sp.Expr) -> sp.Matrix:
    L = REGISTRY[name].image
    comp = [sp.Integer(0)] * 3
    comp[L.xi], comp[L.eta], comp[L.depth] = xi, eta, L.depth_sign * f
    return sp.Matrix(comp)


@functools.cache
def image_from_object(name: str) -> sp.Matrix:
    L = REGISTRY[name].image
    R = object_from_camera(REGISTRY[name])
    v = R.T * sp.Matrix([X - XS, Y - YS, Z - ZS])
    return sp.Matrix([x0 + L.depth_sign * f * v[L.xi] / v[L.depth],
                      y0 + L.depth_sign * f * v[L.eta] / v[L.depth]])


@functools.cache
def object_from_image(name: str) -> sp.Matrix:
    L = REGISTRY[name].image
    R = object_from_camera(REGISTRY[name])
    d = R * camera_vector(name, x - x0, y - y0)
    S = sp.Matrix([XS, YS, ZS])
    k = L.plane_axis
    lam = (c - S[k]) / d[k]
    P = sp.Matrix(S + lam * d)
    P[k] = c
    return P


@functools.cache
def horizontal_from_tilted(name: str) -> sp.Matrix:
    L = REGISTRY[name].image
    d = object_from_camera(REGISTRY[name]) * camera_vector(name, x, y)
    return sp.Matrix([L.depth_sign * f * d[L.xi] / d[L.depth], L.depth_sign * f * d[L.eta] / d[L.depth]])


@functools.cache
def jacobian(name: str) -> sp.Matrix:
    return image_from_object(name).jacobian(sp.Matrix(PARAMS))


V1, V2, V3, T1, T2, T3, W1, W2, W3 = sp.symbols("v1 v2 v3 tx ty tz wx wy wz", real=True)


@functools.cache
def increment(name: str) -> tuple[sp.Matrix, sp.Matrix]:
    """(x − x0, y − y0) of camera-frame vector v, and its 2×6 Jacobian in (t, w) at t = w = 0."""
    L = REGISTRY[name].image
    v, t, w = sp.Matrix([V1, V2, V3]), sp.Matrix([T1, T2, T3]), sp.Matrix([W1, W2, W3])
    skew = sp.Matrix([[0, -W3, W2], [W3, 0, -W1], [-W2, W1, 0]])
    vp = (sp.eye(3) - skew) * (v - t)
    img = sp.Matrix([L.depth_sign * f * vp[L.xi] / vp[L.depth], L.depth_sign * f * vp[L.eta] / vp[L.depth]])
    zero = {T1: 0, T2: 0, T3: 0, W1: 0, W2: 0, W3: 0}
    J = img.jacobian(sp.Matrix([T1, T2, T3, W1, W2, W3])).subs(zero)
    return img.subs(zero), J.applyfunc(sp.simplify)


@functools.cache
def angle_rates(name: str) -> sp.Matrix:
    """3×3: column k the camera-frame rotation vector per unit change of angle k, vee(Rᵀ·∂R/∂t_k)."""
    R = object_from_camera(REGISTRY[name])
    cols = []
    for t in (t1, t2, t3):
        W = (R.T * R.diff(t)).applyfunc(sp.simplify)
        if (W + W.T).applyfunc(sp.simplify) != sp.zeros(3, 3):
            raise SystemExit(f"derivation collinearity: Rᵀ∂R/∂{t} is not skew for {name}")
        cols.append([W[2, 1], W[0, 2], W[1, 0]])
    return sp.Matrix(cols).T


def _close(a: sp.Expr, b: sp.Expr, point: dict) -> bool:
    return abs(sp.N((a - b).subs(point), 60)) < sp.Float("1e-45")


_POINT = {XS: sp.Rational(13, 10), YS: sp.Rational(-7, 5), ZS: sp.Integer(1500), t1: sp.Rational(1, 20),
          t2: sp.Rational(-3, 40), t3: sp.Rational(7, 5), f: sp.Rational(15324, 100), x0: sp.Rational(1, 50),
          y0: sp.Rational(-3, 100), X: sp.Integer(120), Y: sp.Integer(-250), Z: sp.Integer(35)}
_TERRESTRIAL = {**_POINT, ZS: sp.Integer(2), Y: sp.Integer(40), Z: sp.Integer(3), t1: sp.Rational(1, 3),
                t2: sp.Rational(1, 4), t3: sp.Rational(1, 50), f: sp.Integer(21)}


@functools.cache
def all_facts() -> dict[str, bool]:
    """Round trips checked at 60 digits at a sample pose (aerial / terrestrial)."""
    out = {}
    for name in CAMERA_CONVENTIONS:
        point = _TERRESTRIAL if REGISTRY[name].image.plane_axis == 1 else _POINT
        img = image_from_object(name).subs(point)
        k = REGISTRY[name].image.plane_axis
        back = object_from_image(name).subs({**point, x: img[0], y: img[1], c: (X, Y, Z)[k].subs(point)})
        out[f"{name}: image → object on the plane returns the object point (60 digits)"] = all(
            _close(back[i], (X, Y, Z)[i].subs(point), {}) for i in range(3))
    return out


def functions(backend: str) -> list[str]:
    from .codegen import function_source

    out = []
    for name in CAMERA_CONVENTIONS:
        conv = REGISTRY[name]
        a = ", ".join(f"{n}={s}" for n, s in zip(conv.angles, (t1, t2, t3)))
        n = py_name(name)
        out.append(function_source(
            f"image_from_object_{n}", PARAMS, list(image_from_object(name)),
            f"{name}: image coordinates ({', '.join(conv.image.image_names)}) of object point (X, Y, Z) — lecture Q5 "
            f"inverse; angles {a} in radians; f, x0, y0 in image units.", backend))
        out.append(function_source(
            f"image_D_params_{n}", PARAMS, jacobian(name),
            f"{name}: 2×12 Jacobian ∂(image)/∂({', '.join(PARAM_NAMES)}) — lecture Q8.", backend))
        out.append(function_source(
            f"object_from_image_{n}", (XS, YS, ZS, t1, t2, t3, f, x0, y0, x, y, c), list(object_from_image(name)),
            f"{name}: object point (X, Y, Z) of image point (x, y) on the plane {'XYZ'[conv.image.plane_axis]} = c — "
            "lecture Q5.", backend))
        out.append(function_source(
            f"horizontal_from_tilted_{n}", (t1, t2, t3, f, x, y), list(horizontal_from_tilted(name)),
            f"{name}: (x⁰, y⁰) on the untilted image of the same bundle, from (x, y) relative to the principal "
            "point — lecture Q6 transformation formulas.", backend))
        if backend == "numpy":
            img, J = increment(name)
            out.append(function_source(
                f"image_of_camera_{n}", (V1, V2, V3, f), list(img),
                f"{name}: (x − x0, y − y0) of the camera-frame vector v = Rᵀ(P − S) (the first two values of "
                f"image_D_increment_{n}, without the Jacobian).", backend))
            out.append(function_source(
                f"image_D_increment_{n}", (V1, V2, V3, f), list(img) + list(J),
                f"{name}: (x − x0, y − y0) of the camera-frame vector v = Rᵀ(P − S), then the 2×6 Jacobian, row by "
                "row, in a camera-frame translation t and small rotation w of the pose (S + R·t, R·exp([w]×)) at "
                "t = w = 0.", backend))
            a = ", ".join(f"{n_}={s_}" for n_, s_ in zip(conv.angles, (t1, t2, t3)))
            out.append(function_source(
                f"increment_D_angles_{n}", (t1, t2, t3), angle_rates(name),
                f"{name}: 3×3, column k the camera-frame rotation vector w per unit change of angle k ({a}, "
                "radians): vee(Rᵀ·∂R/∂t_k), R = object ← camera.", backend))
    return out


def data() -> dict:
    return {"PARAMETERS": PARAM_NAMES, "CAMERA_CONVENTIONS": CAMERA_CONVENTIONS}


def markdown() -> str:
    lines = ["# Collinearity", "", "R = object ← camera; forward v = Rᵀ(P − S).", ""]
    for name in CAMERA_CONVENTIONS:
        conv = REGISTRY[name]
        sub = dict(zip((t1, t2, t3), sp.symbols(" ".join(conv.angles))))
        fwd = image_from_object(name)
        lines += [f"## {name}", "", "Object → image:", "", "```",
                  sp.pretty(fwd.subs(sub), use_unicode=True, wrap_line=False), "```", "",
                  f"Image → object on {'XYZ'[conv.image.plane_axis]} = c:", "", "```",
                  sp.pretty(object_from_image(name).subs(sub), use_unicode=True, wrap_line=False), "```", ""]
    lines += ["Checked:", ""] + [f"- {k}: {'yes' if v else 'NO'}" for k, v in all_facts().items()]
    return "\n".join(lines) + "\n"
