"""The shading curve: the library's values and messages."""
import numpy as np
import pytest

import chiaro


def test_presets_and_points():
    assert chiaro.ShadingCurve.preset_names() == ["linear", "smooth", "cel"]
    lin = chiaro.ShadingCurve()
    assert lin(0.25) == 0.25 and lin.evaluate(0.75) == 0.75
    smooth = chiaro.ShadingCurve("smooth")
    # Through every control point exactly, constant outside [0, 1] (x is clamped).
    for x, y in smooth.points:
        assert smooth(x) == np.float32(y)
    assert smooth(-3.0) == 0.0 and smooth(7.0) == 1.0
    cel = chiaro.ShadingCurve("cel")
    assert cel(0.4) == 0.0 and cel(0.6) == 1.0


def test_evaluate_arrays_elementwise():
    c = chiaro.ShadingCurve([(0.0, 0.0), (0.5, 0.2), (1.0, 1.0)])
    x = np.linspace(0, 1, 11, dtype=np.float32).reshape(11, 1)
    y = c.evaluate(x)
    assert y.shape == (11, 1) and y.dtype == np.float32
    assert np.all(np.diff(y[:, 0]) >= 0)  # monotone: never overshoots
    assert [c(float(v)) for v in x[:, 0]] == list(y[:, 0])


def test_bad_curves_raise_input_error():
    with pytest.raises(chiaro.InputError) as e:
        chiaro.ShadingCurve("wobbly")
    assert str(e.value).startswith("ShadingCurve")
    with pytest.raises(chiaro.InputError):
        chiaro.ShadingCurve([(0.0, 1.0), (1.0, 0.0)])  # decreasing
    with pytest.raises(chiaro.InputError):
        chiaro.ShadingCurve([(0.5, 0.1), (0.5, 0.2)])  # the same x twice
