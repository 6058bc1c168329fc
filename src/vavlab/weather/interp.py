"""Linear interpolation on the hourly weather grid, value by value (a compiled module).

:func:`hourly_interp` is the arithmetic of ``numpy.interp`` on knots ``0, 1, 2, ... h`` for a
handful of instants, without the cost of small-array calls: the perfect forecast of every zone
step (:class:`vavlab.weather.forecast.OutdoorForecast`). Bit-identical to ``np.interp``
(``tests/weather/test_epw.py``).
"""

from __future__ import annotations


def hourly_interp(values: list[float], period: float, t0: float, offsets: list[float]) -> list[float]:
    """``np.interp((t0 + offsets) % period, range(len(values)), values)`` as a list [same unit as ``values``].

    Parameters
    ----------
    values : list of float
        Value at knot ``j`` h, ``j = 0 .. len(values) - 1``; ``len(values) > period``.
    period : float
        Wrap-around period [h] (> 0): instants are taken modulo it, as ``np.mod`` does.
    t0 : float
        Base instant [h].
    offsets : list of float
        Offsets from ``t0`` [h] (the forecast horizons).
    """
    out: list[float] = []
    for h in offsets:
        t = (t0 + h) % period
        j = int(t)
        xj = float(j)
        if t == xj:  # on a knot: its own value
            out.append(values[j])
            continue
        slope = (values[j + 1] - values[j]) / (float(j + 1) - xj)
        v = slope * (t - xj) + values[j]
        if v != v:  # NaN one way: np.interp tries from the right knot
            v = slope * (t - float(j + 1)) + values[j + 1]
            if v != v and values[j] == values[j + 1]:
                v = values[j]
        out.append(v)
    return out
