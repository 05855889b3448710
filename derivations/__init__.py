"""SymPy derivations: the only source of rotation matrices, collinearity forms and Jacobians.

``python -m derivations`` rewrites ``reference/_generated/`` (mpmath), ``candidates/_generated/``
(the numpy twin) and ``derivations/out/`` (readable formulas), deterministically.
"""
