"""Adapter choice by index (BENZIN_ADAPTER=#N), as benzin.batch's Ray workers use on multi-GPU nodes."""

import pytest

from benzin.errors import GpuError
from benzin.gpu import backend


class FakeAdapter:
    def __init__(self, name, kind="DiscreteGPU", api="Vulkan"):
        self.info = {"device": name, "adapter_type": kind, "backend_type": api}


@pytest.fixture
def eight_gpus(monkeypatch):
    adapters = ([FakeAdapter("llvmpipe", "CPU")] + [FakeAdapter(f"H100 #{i}") for i in range(8)]
                + [FakeAdapter("H100 gl", api="OpenGL")])
    monkeypatch.setattr(backend, "enumerate_adapters", lambda: adapters)
    monkeypatch.delenv("BENZIN_BACKEND", raising=False)  # the suite's GL pass sets it
    monkeypatch.delenv("BENZIN_ADAPTER", raising=False)
    return adapters


def test_index_picks_among_the_best_kind_in_enumeration_order(eight_gpus, monkeypatch):
    assert backend.choose_adapter(adapter="#0") is eight_gpus[1]
    assert backend.choose_adapter(adapter="#5") is eight_gpus[6]
    monkeypatch.setenv("BENZIN_ADAPTER", "#7")
    assert backend.choose_adapter() is eight_gpus[8]
    assert backend.choose_adapter(backend="gl", adapter="#0") is eight_gpus[9]


def test_bad_index_names_what_exists(eight_gpus):
    with pytest.raises(GpuError, match=r"#8: only 8 adapters of the best kind"):
        backend.choose_adapter(adapter="#8")
    with pytest.raises(GpuError, match="must be followed by an adapter index"):
        backend.choose_adapter(adapter="#one")
