"""dacpaint.Perception: the core's perception step on numpy frames of the config's camera."""

import numpy as np
import pytest

import dacpaint


@pytest.fixture(scope="module")
def perception():
    return dacpaint.Perception(dacpaint.default_config().with_overrides({"cs.source": "camera"}))


def test_distance_from_a_frame(perception):
    # The default square (side 0.1 m): pens 4 to 24 mm outside its right edge (y = -0.05), and inside.
    for off in (0.004, 0.012, 0.024, -0.012):
        img = perception.frame((0.0, -0.05 - off))
        assert img.dtype == np.uint8 and img.shape == (120, 160)
        out = perception.step(img)
        assert out["seen"]
        assert abs(out["d"] - abs(off)) < 0.004
        assert out["cs"] == [out["d"] < t for t in (0.005, 0.010, 0.015, 0.020, 0.025)]
        assert (out["sd"] > 0) == (off < 0)  # inside the square: positive
        assert abs(out["pen"][1] - (-0.05 - off)) < 0.002


def test_unseen_holds_and_bad_input(perception):
    before = perception.step(perception.frame((0.0, -0.07)))
    blank = np.full((120, 160), 178, dtype=np.uint8)
    held = perception.step(blank)
    assert not held["seen"] and held["d"] == before["d"]
    with pytest.raises(ValueError):
        perception.step(np.zeros((10, 10), dtype=np.uint8))
    with pytest.raises(TypeError):
        perception.step(np.zeros((120, 160), dtype=np.float64))
