"""Shared fixtures of the srem pytest suite: the checkout's default scene and the shipped library."""

from pathlib import Path

import pytest

import srem

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def scene() -> srem.Scene:
    return srem.Scene.load(ROOT / "scenes" / "default.scene.json")


@pytest.fixture(scope="session")
def library() -> srem.Library:
    return srem.Library.shipped()


@pytest.fixture(scope="session")
def left_plan(scene, library) -> srem.Plan:
    """A plan with frames: the red cube (o1) left of the blue bowl (o3)."""
    return srem.plan(scene, "put the red cube left of the blue bowl", library, frames=True)
