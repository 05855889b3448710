"""Direction angle of a coordinate increment (dX, dY), written from eo-reference's golden/README.md.

Geodetic axes: X north, Y east; the rhumb r = atan(|dY| / |dX|) in degrees, the quarter
I (NE), II (SE: dX < 0 < dY), III (SW), IV (NW), and the direction angle 0° ≤ a < 360°.
An increment on an axis belongs to the quarter that starts there: +X → I, +Y → II, −X → III,
−Y → IV.  (0, 0) has no direction.
"""

import math


class UndefinedDirection(ValueError):
    code = "undefined-direction"


def direction(dx: float, dy: float) -> dict:
    if dx == 0 and dy == 0:
        raise UndefinedDirection("(0, 0) has no direction")
    if dy == 0:
        return {"rhumb": 0.0, "quarter": "I" if dx > 0 else "III", "direction": 0.0 if dx > 0 else 180.0,
                "axis": "+X" if dx > 0 else "-X"}
    if dx == 0:
        return {"rhumb": 90.0, "quarter": "II" if dy > 0 else "IV", "direction": 90.0 if dy > 0 else 270.0,
                "axis": "+Y" if dy > 0 else "-Y"}
    r = math.degrees(math.atan(abs(dy) / abs(dx)))
    if dx > 0:
        quarter, a = ("I", r) if dy > 0 else ("IV", 360.0 - r)
    else:
        quarter, a = ("II", 180.0 - r) if dy > 0 else ("III", 180.0 + r)
    return {"rhumb": r, "quarter": quarter, "direction": a, "axis": ""}
