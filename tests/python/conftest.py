import pathlib

import numpy as np
import pytest

import taylorik as tk

DATA = pathlib.Path(__file__).resolve().parent.parent / "data"


@pytest.fixture(scope="session")
def planar5():
    return tk.load_robot("planar5")


@pytest.fixture(scope="session")
def puma560():
    return tk.load_robot("puma560")


@pytest.fixture(scope="session")
def features_urdf():
    return DATA / "features.urdf"


@pytest.fixture
def rng():
    return np.random.default_rng(2026)
