"""The Examples sections of the public API run and give what they show (doctest), and every
public object of ``vibrocontact.__all__``, ``vibrocontact.geometry`` and ``vibrocontact.fe``
defined in these modules has one."""
from __future__ import annotations

import doctest
import importlib
import inspect

import pytest

import vibrocontact

MODULES = ["vibrocontact.integrate", "vibrocontact.model", "vibrocontact.geometry", "vibrocontact.events",
           "vibrocontact.fe", "vibrocontact.result"]
FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE


@pytest.mark.parametrize("name", MODULES)
def test_examples_run(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=FLAGS, verbose=False, report=True)
    assert result.attempted > 0 and result.failed == 0, result


def public_objects():
    out = [(f"vibrocontact.{n}", getattr(vibrocontact, n)) for n in vibrocontact.__all__]
    for name in ("vibrocontact.geometry", "vibrocontact.fe"):
        module = importlib.import_module(name)
        out += [(f"{name}.{n}", getattr(module, n)) for n in module.__all__]
    return out


OWN = tuple(MODULES)


@pytest.mark.parametrize("qualname, obj", [x for x in public_objects()
                                           if x[1].__module__ in OWN],
                         ids=[q for q, o in public_objects() if o.__module__ in OWN])
def test_public_object_has_an_examples_section(qualname, obj):
    doc = inspect.getdoc(obj) or ""
    assert "Examples\n--------" in doc and ">>> " in doc.split("Examples\n--------")[1], qualname


def test_module_all_lists_every_public_function():
    for name in ("vibrocontact.geometry", "vibrocontact.fe"):
        module = importlib.import_module(name)
        defined = {n for n, f in inspect.getmembers(module, inspect.isfunction)
                   if f.__module__ == name and not n.startswith("_")}
        assert defined == set(module.__all__), name
