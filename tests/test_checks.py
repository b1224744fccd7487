"""The shared checks of a user's numbers: how a value is shown in their messages."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import granshear as gs
from granshear.checks import array_option, int_option, real_option, shown


@given(st.integers())
def test_an_integer_is_shown_whole_up_to_20_digits_else_in_scientific_notation(n):
    text = shown(n)
    digits = str(abs(n))
    if len(digits) <= 20:
        assert text == str(n)
        if abs(n) < 2**63:
            assert shown(np.int64(n)) == text  # its digits, not np.int64(...)
    else:
        mantissa, exponent = text.lstrip("-").split("e+")
        assert int(exponent) == len(digits) - 1
        assert mantissa == f"{digits[0]}.{digits[1:4]}"
        assert text.startswith("-") == (n < 0)


@pytest.mark.parametrize("check", [lambda v: int_option("k", v, 0, 10),
                                   lambda v: real_option("x", v, 0.0, 10.0)])
def test_a_huge_integer_gives_a_short_message(check):
    with pytest.raises(gs.ParameterError, match=r"^\w = 1\.000e\+400 is out of range") as err:
        check(10**400)
    assert len(str(err.value)) < 100


@given(st.lists(st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                          st.integers(-10**30, 10**30)), min_size=1, max_size=8))
def test_an_array_of_numbers_is_taken_exactly_when_every_element_is_finite(values):
    finite = all(np.isfinite(float(v)) for v in values)
    if finite:
        assert array_option("x", values).tolist() == [float(v) for v in values]
    else:
        bad = next(k for k, v in enumerate(values) if not np.isfinite(float(v)))
        with pytest.raises(gs.ParameterError, match=rf"^x\[{bad}\] = .* is out of range"):
            array_option("x", values)


@pytest.mark.parametrize("value", ["abc", None, [1.0, "a"], [True, 0.5], np.array([True]),
                                   [[1.0, 2.0], [3.0]], np.array([1 + 2j]), {"a": 1}])
def test_an_array_of_other_things_is_refused_by_name(value):
    with pytest.raises(gs.ParameterError, match=r"^positions must be an array of real numbers"):
        array_option("positions", value, why=" (disk centres)")


def test_an_array_is_checked_for_its_shape_and_range():
    assert array_option("p", np.zeros((0, 2)), shape=(None, 2)).shape == (0, 2)
    with pytest.raises(gs.ParameterError, match=r"^p must have shape \(n, 2\), got \(3,\)"):
        array_option("p", [1.0, 2.0, 3.0], shape=(None, 2))
    with pytest.raises(gs.ParameterError, match=r"^p must have shape \(4,\), got \(3,\)"):
        array_option("p", [1.0, 2.0, 3.0], shape=(4,))
    with pytest.raises(gs.ParameterError, match=r"^d\[1\] = 0\.0 is out of range: .*0 < x"):
        array_option("d", [1.0, 0.0], lo=0.0, lo_open=True)
    with pytest.raises(gs.ParameterError, match=r"^d\[0, 1\] = 2\.0 is out of range: .*x <= 1"):
        array_option("d", [[1.0, 2.0]], hi=1.0)
    assert array_option("d", [1.0, 1.0], lo=0.0, hi=1.0).tolist() == [1.0, 1.0]
    # An int beyond the floats is named as given, a float's inf as inf.
    with pytest.raises(gs.ParameterError, match=r"^d\[1\] = -1\.000e\+400 is out of range"):
        array_option("d", [1.0, -(10**400)])
    with pytest.raises(gs.ParameterError, match=r"^d = 1\.000e\+400 is out of range"):
        array_option("d", 10**400)
    with pytest.raises(gs.ParameterError, match=r"^d\[1\] = inf is out of range"):
        array_option("d", [1.0, math.inf])
    out = array_option("d", a := np.ones(3))
    assert out is not a and out.dtype == np.float64
