"""The optional C extension of batched EnergyPlus API calls: it must read and write exactly what
one ctypes call per value reads and writes (checked on a real run paused in its callback)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from vavlab.energyplus import CoSimulation
from vavlab.energyplus.episode import batch_module, function_address
from vavlab.energyplus.install import default_weather_path

MODEL = Path(__file__).parent / "data" / "two_zone_box.idf"
BATCH = batch_module()


def test_batch_extension_is_built_in_ci():
    """CI installs the compiled build, which includes the batch extension (an editable source
    checkout runs without it, one ctypes call per value)."""
    if os.environ.get("CI", "").lower() != "true":
        pytest.skip("CI installs the compiled build; a source checkout has no C extension")
    assert BATCH is not None


@pytest.mark.skipif(BATCH is None, reason="the C extension is not built (editable install)")
def test_batch_calls_read_and_write_what_ctypes_does(tmp_path):
    cosim = CoSimulation(MODEL, default_weather_path(), tmp_path)
    try:
        first = cosim.reset()  # EnergyPlus waits inside its first zone-step callback
        ep = cosim._episode
        lib, state = ep.lib_ptr
        get = function_address(lib.getVariableValue)
        handles = list(ep.h_all)
        values = BATCH.read(get, state, handles)
        assert values == [lib.getVariableValue(state, h) for h in handles]
        n = len(first.zones)
        assert values[:n] == first.zone_temperature.tolist()  # what the callback gave the state
        assert values[n : 2 * n] == first.zone_humidity_ratio.tolist()
        clock = [function_address(lib.hour), function_address(lib.zoneTimeStepNum)]
        assert BATCH.ints(state, clock) == [lib.hour(state), lib.zoneTimeStepNum(state)]
        put = function_address(lib.setActuatorValue)
        act = list(ep.h_act[:3])
        BATCH.write(put, state, act, [0.125, 17.25, 0.0075])
        assert [lib.getActuatorValue(state, h) for h in act] == [0.125, 17.25, 0.0075]
        with pytest.raises(TypeError, match="handles must be a list"):
            BATCH.read(get, state, tuple(handles))
        with pytest.raises(ValueError, match="differ in length"):
            BATCH.write(put, state, act, [0.1])
        with pytest.raises(ValueError, match="null"):
            BATCH.read(0, state, handles)
    finally:
        cosim.close()
