"""``python -m eo_reference.candidates.peers.scipy_rotation``: scipy.spatial.transform.Rotation on the rotation family."""

from ..protocol import serve

from .rotation_adapters import SCIPY

if __name__ == "__main__":
    raise SystemExit(serve(SCIPY))
