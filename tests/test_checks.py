"""The shared checks of a user's numbers: how a value is shown in their messages."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import granshear as gs
from granshear.checks import int_option, real_option, shown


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
