"""Shared fixtures of the contact tests: the reference model is built once per session
(and then read from the disk cache, ``WAGON_ENV_CACHE``)."""

import pytest


@pytest.fixture(scope="session")
def ref_model():
    from wagon_env.contact import load_contact_model

    return load_contact_model("s1002_50e3_1in30_1435", progress=False)


@pytest.fixture(scope="session")
def creep_table(ref_model):
    return ref_model.creep
