"""The examples in the docstrings of the reading and precision modules run and hold."""

import doctest

import pytest

from eo_reference import angles, numbers, precision, reading


@pytest.mark.parametrize("module", [reading, numbers, precision, angles], ids=lambda m: m.__name__)
def test_docstring_examples(module):
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0, f"{module.__name__} has no doctest"
    assert result.failed == 0
