"""Device loss is reported: wgpu-py 0.32 only logs "The WGPU device was lost (reason)" on the "wgpu"
logger (from its native callback); benzin records that and the next guarded call raises
DeviceLostError instead of failing somewhere obscure."""

import logging

import weakref

import pytest

from benzin.errors import DeviceLostError
from benzin.gpu import device as device_module
from benzin.gpu.device import default_device


def test_logged_device_loss_becomes_device_lost_error(monkeypatch):
    # The shared device (a second one would break the first on the GL backend); restored afterwards.
    dev = default_device()
    monkeypatch.setattr(dev, "lost_reason", None)
    # The message names no device, so every live one is marked: keep the suite's shared devices out.
    only = weakref.WeakSet([dev])
    monkeypatch.setattr(device_module, "_LIVE_DEVICES", only)
    with dev.guard("before"):
        pass
    # The exact text wgpu-native's device-lost callback hands to wgpu-py's error handler.
    logging.getLogger("wgpu").error("The WGPU device was lost (Destroyed):\ndevice destroyed")
    assert dev.lost_reason is not None and "Destroyed" in dev.lost_reason
    with pytest.raises(DeviceLostError, match="Destroyed"):
        with dev.guard("create a buffer"):
            pass
