"""``python -m eo_reference.candidates.peers.transforms3d_rotation``: transforms3d.euler on the rotation family."""

from ..protocol import serve

from .rotation_adapters import TRANSFORMS3D

if __name__ == "__main__":
    raise SystemExit(serve(TRANSFORMS3D))
