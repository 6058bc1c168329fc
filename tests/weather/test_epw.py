import numpy as np
import pytest

from vavlab.energyplus.install import default_weather_path
from vavlab.errors import InputFileError
from vavlab.weather import OutdoorForecast, WeatherFileError, hour_of_year, read_epw


@pytest.fixture(scope="module")
def chicago():
    return read_epw()


def test_default_is_chicago_tmy3(chicago):
    assert chicago.path == default_weather_path()
    assert chicago.location.wmo == "725300"
    assert chicago.location.latitude == pytest.approx(41.98)
    assert len(chicago.data) == 8760


def test_july_statistics_match_spec(chicago):
    # system.md §3: July monthly mean ≈ 23 °C, daily highs ≈ 29 °C (tolerance 1.5 K)
    july = chicago.data[chicago.data["month"] == 7]
    assert july["drybulb"].mean() == pytest.approx(23.0, abs=1.5)
    assert july.groupby("day")["drybulb"].max().mean() == pytest.approx(29.0, abs=1.5)


def test_perfect_forecast_equals_file_values(chicago):
    f = OutdoorForecast(chicago)
    # At 12:00 on 1 July the 1..4 h forecasts are the EPW values of hours 13..16 of that day.
    day = chicago.data[(chicago.data["month"] == 7) & (chicago.data["day"] == 1)]["drybulb"].to_numpy()
    np.testing.assert_allclose(f(7, 1, 12.0), day[12:16])
    # Half way between hourly values: linear interpolation (as EnergyPlus does).
    np.testing.assert_allclose(f(7, 1, 11.5)[0], 0.5 * (day[11] + day[12]))


def test_perfect_forecast_memo_gives_fresh_copies_of_the_same_values(chicago):
    f = OutdoorForecast(chicago)
    first = f(7, 2, 14.25)
    # by hand: EPW value k belongs to the end of hour k + 1 of the year; 14.25 h on 2 July
    # + 1 h is a quarter of the way from the value ending 15:00 to the one ending 16:00
    t = chicago.data["drybulb"].to_numpy()
    k = (181 + 1) * 24 + 15 - 1
    np.testing.assert_allclose(first[0], t[k] + 0.25 * (t[k + 1] - t[k]), rtol=0, atol=1e-12)
    first[:] = -99.0  # a caller that writes into its forecast must not change the next one
    again = f(7, 2, 14.25)
    np.testing.assert_array_equal(again, OutdoorForecast(chicago)(7, 2, 14.25))
    assert again is not f(7, 2, 14.25)
    # noisy forecasts are not memoised: two calls at the same instant draw new errors
    noisy = OutdoorForecast(chicago, noise_std=0.5, seed=3)
    assert not np.array_equal(noisy(7, 2, 14.25), noisy(7, 2, 14.25))


def test_perfect_forecast_is_bit_identical_to_numpy_interp(chicago):
    """The scalar interpolation of the perfect forecast gives exactly np.interp's values:
    every 5-min zone step start of the year (warm-up hours and the year's wrap included),
    the default and fractional horizons."""
    for horizons in ((1.0, 2.0, 3.0, 4.0), (0.25, 1.5, 23.99, 30.0)):
        f = OutdoorForecast(chicago, horizons_h=horizons)
        for step in range(0, 8760 * 12, 7):
            doy, minute = divmod(step * 5, 24 * 60)
            month = int(np.searchsorted(np.cumsum([31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31]), doy, "right")) + 1
            day = doy - [0, 31, 59, 90, 120, 151, 181, 212, 243, 273, 304, 334][month - 1] + 1
            hour = minute / 60.0 + 1.0 / 60.0 * (step % 3) / 7.0  # off-grid instants too
            t0 = hour_of_year(month, day, hour)
            ref = f.temperature_at(t0 + f.horizons_h)
            got = f(month, day, hour)
            assert got.tobytes() == ref.tobytes(), (month, day, hour)


def test_noisy_forecast_is_seeded(chicago):
    a = OutdoorForecast(chicago, noise_std=0.5, seed=7)
    b = OutdoorForecast(chicago, noise_std=0.5, seed=7)
    c = OutdoorForecast(chicago, noise_std=0.5, seed=8)
    xa, xb, xc = a(7, 3, 9.0), b(7, 3, 9.0), c(7, 3, 9.0)
    np.testing.assert_array_equal(xa, xb)
    assert not np.array_equal(xa, xc)
    assert np.all(np.abs(xa - OutdoorForecast(chicago)(7, 3, 9.0)) < 0.5 * 5 * 2)


def test_hour_of_year():
    assert hour_of_year(1, 1, 0.0) == 0.0
    assert hour_of_year(7, 1, 0.0) == 181 * 24
    assert hour_of_year(12, 31, 24.0) == 8760.0
    assert type(hour_of_year(3, 1, 1.5)) is float and hour_of_year(3, 1, 1.5) == 59 * 24 + 1.5


def test_missing_file():
    with pytest.raises(InputFileError, match="weather file not found: .*nope.epw.*Fix"):
        read_epw("nope.epw")


def _write(tmp_path, lines):
    path = tmp_path / "bad.epw"
    path.write_text("\n".join(lines) + "\n", encoding="latin-1")
    return path


def _good_lines():
    return default_weather_path().read_text(encoding="latin-1").splitlines()


def test_malformed_header(tmp_path):
    lines = _good_lines()
    lines[0] = "NOT A LOCATION,x"
    with pytest.raises(WeatherFileError, match="header line 1 should start with 'LOCATION'"):
        read_epw(_write(tmp_path, lines))


def test_truncated_data(tmp_path):
    lines = _good_lines()[:-5]
    with pytest.raises(WeatherFileError, match="not a whole number of days"):
        read_epw(_write(tmp_path, lines))


def test_non_numeric_and_out_of_range(tmp_path):
    lines = _good_lines()
    fields = lines[100].split(",")
    fields[6] = "abc"
    lines[100] = ",".join(fields)
    with pytest.raises(WeatherFileError, match="data line 101: drybulb is not a number"):
        read_epw(_write(tmp_path, lines))
    lines = _good_lines()
    fields = lines[100].split(",")
    fields[6] = "99.9"
    lines[100] = ",".join(fields)
    with pytest.raises(WeatherFileError, match="drybulb = 99.9 °C outside the plausible range"):
        read_epw(_write(tmp_path, lines))


def test_not_an_epw(tmp_path):
    path = tmp_path / "x.epw"
    path.write_text("hello\n")
    with pytest.raises(WeatherFileError, match="only 1 lines"):
        read_epw(path)


def test_memo_tables_give_the_forecast_itself_and_only_for_a_perfect_one():
    """The compiled loop calls ``interp.perfect_forecast`` with ``memo_tables()``: the values must
    be the forecast's own at every zone-step start of a day, each call a fresh copy; a noisy
    forecast or a subclass with its own ``__call__`` gives None (the loop calls the object)."""
    from vavlab.weather.interp import perfect_forecast

    wx = read_epw(None)
    fc = OutdoorForecast(wx)
    tables = fc.memo_tables()
    assert tables is not None
    for k in range(288):
        hour = k / 12.0
        got = perfect_forecast(tables[0], tables[1], tables[2], tables[3], 7, 15, hour, tables[4])
        ref = OutdoorForecast(wx)(7, 15, hour)  # a fresh memo: computed, not copied
        assert np.array_equal(got, ref) and got.dtype == ref.dtype
        got[:] = -99.0  # the caller's copy: the memo keeps its values
        assert np.array_equal(fc(7, 15, hour), ref)
    assert np.array_equal(fc(np.int64(7), np.int64(15), np.float64(6.5)), fc(7, 15, 6.5))
    assert OutdoorForecast(wx, noise_std=0.5, seed=1).memo_tables() is None

    class Shifted(OutdoorForecast):
        def __call__(self, month, day, hour):
            return super().__call__(month, day, hour) + 1.0

    assert Shifted(wx).memo_tables() is None
