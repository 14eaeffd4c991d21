"""Checks of a RunSummary against summary.json, shared by test_summary.py
and test_parity.py."""

import math

# A run of half a second (51 steps at the default dt).
SHORT_SPIRAL = "spiral: {radius: 0.02, pitch: 0.01, turns: 1, duration: 0.5}\n"


def record_attributes(obj):
    """The attribute names of a bound record (its properties)."""
    return {k for k, v in vars(type(obj)).items() if isinstance(v, property)}


def assert_mirrors(obj, value, path="summary", skip=()):
    """`obj` (RunSummary, one of its records, a list or a value) is `value`, the
    same part of summary.json as json.loads reads it: a dict's keys are the
    record's attributes, its values theirs (None: an attribute None, or a
    non-finite float, which the file writes as null). The file leaves out
    only the zero fallback counts and the oracle of a run that is not one."""
    if isinstance(value, dict):
        assert hasattr(obj, "as_dict"), f"{path}: {type(obj).__name__} is not a record"
        attrs = record_attributes(obj)
        for k in attrs - set(value):
            v = getattr(obj, k)
            omitted = (path.endswith(".fallback_reasons") and v == 0) or (
                path == "summary" and k == "oracle" and v is None)
            assert omitted, f"{path}.{k} = {v!r} is not in summary.json"
        for k, v in value.items():
            if k in skip:
                continue
            assert k in attrs, f"{path}.{k} is not an attribute"
            assert_mirrors(getattr(obj, k), v, f"{path}.{k}")
    elif isinstance(value, list):
        assert isinstance(obj, list) and len(obj) == len(value), path
        for i, (o, v) in enumerate(zip(obj, value)):
            assert_mirrors(o, v, f"{path}[{i}]")
    elif value is None:
        assert obj is None or (isinstance(obj, float) and not math.isfinite(obj)), (path, obj)
    else:
        assert type(obj) is type(value), (path, obj, value)
        assert obj == value, (path, obj, value)
