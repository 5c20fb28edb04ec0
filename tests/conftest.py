"""Taichi is initialised once per test session, on the CPU in f64."""
import pytest

from taichi_crusher import runtime


@pytest.fixture(scope="session", autouse=True)
def taichi_cpu():
    runtime.init(arch="cpu", precision="f64")
    yield
